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
        chosen = load_product_file(product_file, expected_name=spec.name) if product_file else spec
        return product_model(chosen.default_screws if screws is None else int(screws), chosen)

    register.product(spec.name, factory, description=spec.description)
