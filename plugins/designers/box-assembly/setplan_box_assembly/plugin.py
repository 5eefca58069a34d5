"""Entry point of the box-assembly designer plugin."""
from __future__ import annotations

import setplan

from .model import OBJECT, product_model
from .product_file import DEFAULT_FILE, load_product_file


@setplan.hookimpl
def setplan_designer_register(register) -> None:
    spec = load_product_file(DEFAULT_FILE)
    register.base(OBJECT, "physical parts and workpieces")

    def factory(screws: int | None = None, product_file: str | None = None, **_ignored):
        """The box with its lid and screws.

        Args:
            screws: number of screws (default: the product file's default)
            product_file: the designer's product file (YAML; default: the embedded one)
        """
        chosen = load_product_file(product_file, expected_name=spec.name) if product_file else spec
        return product_model(chosen.default_screws if screws is None else int(screws), chosen)

    # the embedded file's range is checked by the model; a product file may allow more screws.
    # The showcase is shown in the dual-arm cell when several cells are installed and none
    # is chosen (--cell picks any other)
    register.product(spec.name, factory, description=spec.description, cell="dualarm-cell", params={
        "screws": {"type": int, "default": spec.default_screws, "min": 1,
                   "help": f"number of screws ({spec.min_screws}..{spec.max_screws} with the embedded "
                           f"product file, default {spec.default_screws})"}})
