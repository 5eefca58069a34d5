"""setplan-geometry: a python-fcl collision world of any arms and objects of any shape, IK through
the arm suppliers' kinematics, OMPL motion planning, trajectory re-checks, generic skills and
the geometric twins of discrete skills. Names no arm model, product or cell (docs/engines.md).
"""
