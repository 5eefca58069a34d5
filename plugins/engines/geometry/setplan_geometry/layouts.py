"""Point layouts a cell places things with (grids centred on a frame, ordered for filling),
and the part sizes and bodies a cell reads from a product model."""
from __future__ import annotations

from setplan.shapes import Solid


def centred_grid(n: int, pitch: float, cols: int) -> list[tuple[float, float]]:
    """n points, row by row in `cols` columns `pitch` apart, the grid centred on the origin."""
    rows = max(1, (n + cols - 1) // cols)
    out = []
    for i in range(n):
        r, c = divmod(i, cols)
        out.append(((c - (cols - 1) / 2) * pitch, (r - (rows - 1) / 2) * pitch))
    return out


def face_grid(n: int, face_xy, z: float, cols: int, rows: int) -> list[tuple[float, float, float]]:
    """The first n of cols x rows points spread evenly over a face of size face_xy (centred on
    the origin, at height z), the ones nearest the centre first."""
    if n > cols * rows:
        raise ValueError(f"{n} points do not fit a {cols} x {rows} grid")
    sx, sy = face_xy
    dx, dy = sx / (cols + 1), sy / (rows + 1)
    mc, mr = (cols - 1) / 2, (rows - 1) / 2
    order = sorted(((c, r) for c in range(cols) for r in range(rows)),
                   key=lambda cr: (abs(cr[0] - mc) + abs(cr[1] - mr), cr))
    return [(-sx / 2 + dx * (c + 1), -sy / 2 + dy * (r + 1), z) for c, r in order[:n]]


def part_sizes(product, defaults: dict) -> dict[str, tuple[float, float, float]]:
    """Full side lengths (extents) by part kind: `defaults`, then the "size" role of the
    product's part instances, then the extents of the bodies it declares (ProductModel.bodies:
    what the designer declared wins)."""
    sizes = {k: tuple(v) for k, v in defaults.items()}
    if product is None:
        return sizes
    for part in product.instances:
        if part.get("size") is not None and part.get("kind") is not None:
            sizes[part["kind"]] = tuple(float(v) for v in part["size"])
    sizes.update({k: tuple(float(v) for v in body.extent) for k, body in product.bodies.items()})
    return sizes


def part_bodies(product) -> tuple[tuple[str, Solid], ...]:
    """The bodies the product declares by part kind, sorted (hashable: a cache key of a
    cell's geometric model); empty without a product."""
    return tuple(sorted((product.bodies if product is not None else {}).items()))


def count_of(product, kind: str) -> int:
    """How many part instances of `kind` the product has."""
    return 0 if product is None else sum(1 for part in product.instances if part.get("kind") == kind)


def refuse_sizes(cell: str, sizes: dict, checks) -> None:
    """Raise a ValueError that names the cell and every part it cannot build: `checks` are
    functions (kind, size) -> reason or None (e.g. the arm supplier's `ungraspable`)."""
    problems = [why for kind, size in sizes.items() for check in checks if (why := check(kind, size))]
    if problems:
        raise ValueError(f"{cell} cannot build this product: " + "; ".join(problems))


def covers(base_size, cover_size, cover: str, base: str) -> str | None:
    """Why a part (`cover`) does not cover another's (`base`) top face, or None: their
    footprints must be equal within 1 mm."""
    if any(abs(a - b) > 0.001 for a, b in zip(base_size[:2], cover_size[:2])):
        return (f"{cover} footprint {1000 * cover_size[0]:.0f} x {1000 * cover_size[1]:.0f} mm does not match the "
                f"{base}'s {1000 * base_size[0]:.0f} x {1000 * base_size[1]:.0f} mm")
    return None
