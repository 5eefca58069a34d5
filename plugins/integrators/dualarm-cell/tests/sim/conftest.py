"""One SimCell for the whole sim test session (the first picture of a process costs ~4 s on
lavapipe; building a cell ~0.4 s). Tests reset it as they need."""
import numpy as np
import pytest
from setplan_dualarm_cell import layout as L
from setplan_dualarm_cell.sim import SimCell
from setplan_panda.model import arm_model
from sim_helpers import nominal_priors, object_specs


@pytest.fixture(scope="session")
def cell():
    return SimCell(n_screws=8, noise=0.05, seed=0, arm=arm_model())     # <= 10: the magazine layout L2 plans with


@pytest.fixture(scope="session")
def iks():
    from ik_helper import PandaIK
    T = {a: np.eye(4) for a in L.ARM_NAMES}
    for a in L.ARM_NAMES:
        T[a][:3, 3] = L.ARM_BASE_XYZ[a]
    return {a: PandaIK(T[a]) for a in L.ARM_NAMES}


@pytest.fixture(scope="session")
def localize_cell():
    """cell -> {name: Estimate} from one static depth picture."""
    from setplan_vision.localizer import localize

    def run(c):
        cloud = c.render_static()
        return localize(cloud.points, object_specs(), nominal_priors(), c.workspace_bounds, cloud.camera_position)
    return run
