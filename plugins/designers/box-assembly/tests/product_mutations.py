"""Structure-aware mutations of the shipped product file, for property tests and the fuzz
benchmark (bench/bench_fuzz_inputs.py): drop, rename, duplicate and add keys, change types,
extreme numbers, unicode, and text-level damage (bytes, truncation, anchors, tags, nesting).

One function, `mutate(rnd)`, driven by a `random.Random`: hypothesis supplies a seeded one
(`st.randoms()`), the benchmark its own, so both run the same mutations.
"""
from __future__ import annotations

import copy
import random
import tempfile
import time
from pathlib import Path

import yaml
from setplan_box_assembly.model import product_model
from setplan_box_assembly.product_file import (
    DEFAULT_FILE,
    ProductFileError,
    load_product_file,
)

SHIPPED_TEXT = DEFAULT_FILE.read_text()
SHIPPED = yaml.safe_load(SHIPPED_TEXT)

VALUES = [None, True, False, 0, -1, 1, 2, 59, 60, 61, 500, 501, 10**6, 2**63, -(2**63), 10**50,
          0.0, -0.0, 1e-300, 1e300, 1.7e308, float("inf"), float("-inf"), float("nan"), 0.05, "",
          "all", "none", "x" * 5000, "\u00e9\u00e8", "\U0001F600", "\u202e", "\x00", "1e300",
          [], {}, [1, 2, 3], [0.1, 0.1], [0.1, 0.1, 0.1, 0.1], [[0.1]], {"a": 1}, ["x", "y", "z"],
          [float("nan")] * 3, [True, 0.1, 0.1]]
KEYS = ["colour", "lid_atached", "Product", "part", "sizes", "size ", "screw", "defualt", "mini",
        "\u00e9", "\U0001F600", "", " ", "1", "goal\u200b", "screws_inserted", "max"]
TEXT_JUNK = ["&a ", "*a", "!!python/object/apply:os.system [echo hi]", "!!binary aGVsbG8=",
             "!!set {a, b}", "!!timestamp 2001-12-14", "!!str", "!!int", "!!float", "? [a]\n: 1\n",
             "[" * 200, "{" * 50, "\t", "\r\n", "\ufeff", "%YAML 1.2\n---\n", "---\n", "...\n",
             "'unclosed", '"\\x', "- - -", ": :", "#", "1" + "0" * 5000, "0x" + "f" * 64, ".inf",
             ".nan", "~", "<<: {a: 1}", "\u2028", "\x85"]


def _paths(node, prefix=()):
    """Every path into the parsed file (mappings by key, lists by index)."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _parent(data, path):
    node = data
    for part in path[:-1]:
        node = node[part]
    return node


def _rename(key: str, rnd: random.Random) -> str:
    ops = [lambda k: k[:-1], lambda k: k + rnd.choice("sx_"), lambda k: k.upper(),
           lambda k: k.replace("_", "-"), lambda k: k[:1] + k[2:] if len(k) > 2 else k + k,
           lambda k: rnd.choice(KEYS)]
    return rnd.choice(ops)(str(key))


def _tree_mutation(data, rnd: random.Random) -> None:
    paths = [p for p in _paths(data) if p]
    path = rnd.choice(paths)
    parent, last = _parent(data, path), path[-1]
    op = rnd.randrange(6)
    if op == 0:                                          # drop
        parent.pop(last)
    elif op == 1 and isinstance(parent, dict):           # rename (misspell)
        parent[_rename(last, rnd)] = parent.pop(last)
    elif op == 2:                                        # change type / extreme value
        parent[last] = copy.deepcopy(rnd.choice(VALUES))
    elif op == 3 and isinstance(parent, dict):           # unknown key next to it
        parent[rnd.choice(KEYS)] = copy.deepcopy(rnd.choice(VALUES))
    elif op == 4:                                        # swap with another subtree
        other = rnd.choice(paths)
        try:
            parent[last] = copy.deepcopy(_parent(data, other)[other[-1]])
        except (KeyError, IndexError, TypeError):
            pass
    else:                                                # numbers scaled to extremes
        value = parent[last]
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[last] = value * rnd.choice([-1, 0, 1e3, 1e-9, 1e308, 10**9])


def _text_mutation(text: str, rnd: random.Random) -> bytes:
    lines = text.splitlines(keepends=True) or [""]
    op = rnd.randrange(6)
    k = rnd.randrange(len(lines))
    if op == 0:                                          # duplicate a line (duplicate key)
        lines.insert(k, lines[k])
    elif op == 1:                                        # junk (anchors, tags, nesting) inside a line
        pos = rnd.randrange(len(lines[k]) + 1)
        lines[k] = lines[k][:pos] + rnd.choice(TEXT_JUNK) + lines[k][pos:]
    elif op == 2:                                        # truncate
        return "".join(lines).encode()[:rnd.randrange(len(text) + 1)]
    elif op == 3:                                        # random bytes (invalid UTF-8 too)
        raw = bytearray("".join(lines).encode())
        for _ in range(rnd.randint(1, 4)):
            raw.insert(rnd.randrange(len(raw) + 1), rnd.randrange(256))
        return bytes(raw)
    elif op == 4:                                        # unicode in a line
        pos = rnd.randrange(len(lines[k]) + 1)
        lines[k] = lines[k][:pos] + chr(rnd.choice([0xe9, 0x2028, 0x202e, 0xfeff, 0x1F600, 0x85, 0x0, 0xd7ff]))
        lines[k] += "\n"
    else:                                                # an alias bomb ahead of the file
        lines.insert(0, 'a: &a ["x","x","x"]\nb: &b [*a,*a,*a]\n')
    return "".join(lines).encode("utf-8", "surrogatepass")


def mutate(rnd: random.Random) -> bytes:
    """One to three structure-aware mutations of the shipped product file."""
    data = copy.deepcopy(SHIPPED)
    for _ in range(rnd.randint(1, 3)):
        if not isinstance(data, dict) or not data:
            break
        _tree_mutation(data, rnd)
    try:
        text = yaml.safe_dump(data, sort_keys=False, allow_unicode=rnd.random() < 0.5)
    except (ValueError, yaml.YAMLError):                 # e.g. an int too long to print
        text = SHIPPED_TEXT
    if rnd.random() < 0.5:
        return _text_mutation(text, rnd)
    return text.encode("utf-8", "surrogatepass")


def check(raw: bytes, directory: Path | None = None) -> tuple[str, float]:
    """Load `raw` as a product file (and build its model when it loads): 'ok', 'refused'
    (a ProductFileError) or 'uncaught: <type>: <message>'; and the seconds it took."""
    t0 = time.perf_counter()
    with tempfile.NamedTemporaryFile("wb", suffix=".yaml", dir=directory, delete=False) as fh:
        fh.write(raw)
        path = Path(fh.name)
    try:
        spec = load_product_file(path, expected_name="box-assembly")
        product_model(spec.default_screws, spec)
        outcome = "ok"
    except ProductFileError as exc:
        outcome = "refused" if str(path) in str(exc) else f"uncaught: error without the file name: {exc}"
    except Exception as exc:        # noqa: BLE001 - what the fuzzer counts
        outcome = f"uncaught: {type(exc).__name__}: {exc}"[:300]
    finally:
        path.unlink()
    return outcome, time.perf_counter() - t0
