"""Parameters that products and cells declare, read the way typer and click read them.

A factory's keyword parameters are its parameters: the name, the default, the type from the
annotation (`int | None` is an int), the help from the docstring (`Args:` in Google style,
`:param name:` in Sphinx style). A registration may declare them explicitly instead or in
addition (`register.product(name, factory, params={"parts": Param(int, 4, "...", min=1)})`),
with a type, a range, choices and help. The command line offers each as `--param NAME=VALUE`
and as its own flag; the kernel checks names and values, so no caller needs to know a
product's parameters.
"""
from __future__ import annotations

import inspect
import re
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

_TYPES = {"int": int, "float": float, "str": str, "bool": bool}
_TRUE, _FALSE = {"1", "true", "yes", "on"}, {"0", "false", "no", "off"}


class ParamError(ValueError):
    """A parameter value or name that the product or cell does not accept."""


@dataclass(frozen=True)
class Param:
    """One declared parameter: its type, default, help and the values it accepts."""

    type: type = str
    default: Any = None
    help: str = ""
    min: float | None = None
    max: float | None = None
    choices: tuple | None = None
    name: str = ""
    owner: str = ""              # "product NAME" or "cell NAME": where it was declared

    def parse(self, value: Any) -> Any:
        """`value` (a string from the command line, or a Python value) as this type, checked."""
        where = f"{self.owner} parameter {self.name!r}" if self.owner else f"parameter {self.name!r}"
        try:
            if isinstance(value, str) and self.type is not str:
                if self.type is bool:
                    low = value.strip().lower()
                    if low not in _TRUE | _FALSE:
                        raise ValueError(f"not a truth value: {value!r}")
                    out: Any = low in _TRUE
                else:
                    out = self.type(value.strip())
            elif self.type is float and isinstance(value, int) and not isinstance(value, bool):
                out = float(value)
            elif value is None or isinstance(value, self.type):
                out = value
            else:
                raise ValueError(f"expected {self.type.__name__}, got {type(value).__name__} {value!r}")
        except (TypeError, ValueError) as exc:
            raise ParamError(f"{where}: {exc}") from None
        if out is None:
            return out
        if (self.min is not None and out < self.min) or (self.max is not None and out > self.max):
            lo = "" if self.min is None else f"{self.min:g}"
            hi = "" if self.max is None else f"{self.max:g}"
            raise ParamError(f"{where}: {out!r} is outside {lo}..{hi}")
        if self.choices is not None and out not in self.choices:
            raise ParamError(f"{where}: {out!r} is not one of {list(self.choices)}")
        return out

    def describe(self) -> str:
        bits = [self.type.__name__]
        if self.min is not None or self.max is not None:
            bits.append(f"{'' if self.min is None else f'{self.min:g}'}..{'' if self.max is None else f'{self.max:g}'}")
        if self.choices is not None:
            bits.append("{" + ",".join(map(str, self.choices)) + "}")
        bits.append(f"default {self.default!r}")
        return ", ".join(bits)

    def to_json(self) -> dict:
        return {"name": self.name, "type": self.type.__name__, "default": self.default, "help": self.help,
                "min": self.min, "max": self.max,
                "choices": None if self.choices is None else list(self.choices), "declared_by": self.owner}


@dataclass
class ParamSet:
    """The parameters of one factory, in declaration order."""

    params: dict[str, Param] = field(default_factory=dict)
    open: bool = False            # the factory takes **kwargs: it is handed every parameter

    def names(self) -> list[str]:
        return list(self.params)


def declared(factory: Callable[..., Any], explicit: Mapping[str, Any] | None = None,
             owner: str = "", skip: Sequence[str] = ()) -> ParamSet:
    """The parameters of `factory`: its keyword parameters (minus `skip`, what the kernel
    passes itself), then the `explicit` declarations, which win."""
    out = ParamSet()
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):
        sig = None
    helps = _docstring_help(inspect.getdoc(factory) or "")
    hints = _hints(factory)
    if sig is not None:
        for p in sig.parameters.values():
            if p.kind is p.VAR_KEYWORD:
                out.open = True
                continue
            if p.kind in (p.VAR_POSITIONAL, p.POSITIONAL_ONLY) or p.name in skip or p.name.startswith("_"):
                continue
            default = None if p.default is p.empty else p.default
            typ = _plain_type(hints.get(p.name, p.annotation), default)
            out.params[p.name] = Param(typ, default, helps.get(p.name, ""), name=p.name, owner=owner)
    for name, spec in (explicit or {}).items():
        base = out.params.get(name, Param(name=name, owner=owner))
        if isinstance(spec, Param):
            spec = replace(spec, name=name, owner=owner, help=spec.help or base.help)
        elif isinstance(spec, Mapping):
            typ = spec.get("type", base.type)
            typ = _TYPES.get(typ, typ) if isinstance(typ, str) else typ
            spec = Param(typ, spec.get("default", base.default), spec.get("help", base.help),
                         spec.get("min"), spec.get("max"),
                         None if spec.get("choices") is None else tuple(spec["choices"]), name, owner)
        else:
            raise TypeError(f"parameter {name!r}: declare it as a Param or a dict, got {type(spec).__name__}")
        out.params[name] = spec
    return out


def _hints(factory) -> dict:
    try:
        return typing.get_type_hints(factory)
    except Exception:  # noqa: BLE001 - unresolvable annotations: fall back to the raw ones
        return {}


def _plain_type(annotation: Any, default: Any) -> type:
    """int for `int`, `int | None`, `Optional[int]`, "int"; else the default's type; else str."""
    if isinstance(annotation, str):
        names = [a.strip() for a in annotation.split("|") if a.strip() != "None"]
        annotation = _TYPES.get(names[0], str) if len(names) == 1 else inspect.Parameter.empty
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        annotation = args[0] if len(args) == 1 else inspect.Parameter.empty
    if annotation in (int, float, str, bool):
        return annotation
    if default is not None and type(default) in (int, float, str, bool):
        return type(default)
    return str


def _docstring_help(doc: str) -> dict[str, str]:
    """Parameter help from a Google-style `Args:` section or Sphinx-style `:param x:` lines."""
    helps: dict[str, str] = {}
    for m in re.finditer(r":param\s+(?:\w+\s+)?(\w+):\s*(.+)", doc):
        helps[m.group(1)] = m.group(2).strip()
    section = re.search(r"^(?:Args|Arguments|Parameters):\s*\n((?:[ \t]+.*\n?)+)", doc, re.MULTILINE)
    if section:
        name, indent, text = None, 0, []
        entries: list[tuple[str, list[str]]] = []
        for line in section.group(1).splitlines():
            m = re.match(r"^([ \t]+)(\w+)(?:\s*\([^)]*\))?:\s*(.*)$", line)
            depth = len(line) - len(line.lstrip())
            if m and (name is None or depth <= indent):
                name, indent, text = m.group(2), len(m.group(1)), [m.group(3).strip()]
                entries.append((name, text))
            elif name is not None and line.strip():
                text.append(line.strip())          # an entry's continuation lines: the whole sentence
        for key, words in entries:
            helps.setdefault(key, " ".join(w for w in words if w))
    return helps


def accepted(factory: Callable[..., Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """The part of `values` that `factory` accepts by keyword (all of it with **kwargs): the
    kernel calls factories written for older kernels without the arguments they lack."""
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):
        return dict(values)
    if any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values()):
        return dict(values)
    names = {p.name for p in sig.parameters.values() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)}
    return {k: v for k, v in values.items() if k in names}
