"""Validation of a parsed YAML document against a JSON Schema (the subset the specs use).

One error, the first found, as a :class:`~dualspin.errors.ParameterError` naming the dotted
key (``requirements.pointing.max_deg``) and the reason in one line. Supported keywords:
``type``, ``properties``, ``required``, ``additionalProperties: false``, ``minProperties``,
``items``, ``minItems``, ``maxItems``, ``enum``, ``minimum``, ``maximum``,
``exclusiveMinimum``, ``exclusiveMaximum``, ``pattern`` and local ``$ref``. Types follow
YAML 1.2 as the case loader reads it: a bool is not a number, an integer is a number.
"""

from __future__ import annotations

import math
import re
from functools import cache
from importlib import resources

from dualspin.errors import ParameterError, is_integer, is_number

_TYPES = {
    "object": (lambda v: isinstance(v, dict), "a mapping"),
    "array": (lambda v: isinstance(v, list), "a list"),
    "number": (lambda v: is_number(v) and math.isfinite(v), "a finite number"),
    "integer": (is_integer, "an integer"),
    "string": (lambda v: isinstance(v, str), "a string"),
    "boolean": (lambda v: isinstance(v, bool), "true or false"),
}


@cache
def load_schema(name: str) -> dict:
    """A schema shipped in ``dualspin/schemas`` (``design`` -> design.schema.yaml)."""
    import yaml

    text = resources.files("dualspin.schemas").joinpath(f"{name}.schema.yaml").read_text()
    return yaml.safe_load(text)


def _resolve(schema: dict, node: dict) -> dict:
    ref = node.get("$ref")
    if ref is None:
        return node
    target = schema
    for part in ref.removeprefix("#/").split("/"):
        target = target[part]
    return {**_resolve(schema, target), **{k: v for k, v in node.items() if k != "$ref"}}


def _show(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def validate(document, schema: dict, root: str = "") -> None:
    """Raise ParameterError for the first place ``document`` breaks ``schema``."""
    _check(document, schema, schema, root)


def _join(path: str, key) -> str:
    return f"{path}.{key}" if path else str(key)


def _check(value, node: dict, schema: dict, path: str) -> None:
    node = _resolve(schema, node)
    where = path or "spec"
    kind = node.get("type")
    if kind is not None:
        test, words = _TYPES[kind]
        if not test(value):
            got = "nothing" if value is None else f"{type(value).__name__} {_show(value)}"
            raise ParameterError(where, f"must be {words}, got {got}")
    if "enum" in node and value not in node["enum"]:
        raise ParameterError(where, f"must be one of {node['enum']}, got {_show(value)}")
    if is_number(value):
        for key, ok, words in (("minimum", lambda v, b: v >= b, ">="),
                               ("exclusiveMinimum", lambda v, b: v > b, ">"),
                               ("maximum", lambda v, b: v <= b, "<="),
                               ("exclusiveMaximum", lambda v, b: v < b, "<")):
            if key in node and not ok(value, node[key]):
                raise ParameterError(where, f"must be {words} {node[key]:g}, got {value:g}")
    if isinstance(value, str) and "pattern" in node and not re.search(node["pattern"], value):
        raise ParameterError(where, f"must match {node['pattern']!r}, got {_show(value)}")
    if isinstance(value, list):
        for key, ok, words in (("minItems", lambda n, b: n >= b, "at least"),
                               ("maxItems", lambda n, b: n <= b, "at most")):
            if key in node and not ok(len(value), node[key]):
                raise ParameterError(where, f"must have {words} {node[key]} items, got "
                                            f"{len(value)}")
        if "items" in node:
            for i, item in enumerate(value):
                _check(item, node["items"], schema, f"{where}[{i}]")
    if isinstance(value, dict):
        props = node.get("properties", {})
        for key in value:
            if not isinstance(key, str):
                raise ParameterError(_join(path, _show(key)), "keys must be strings")
        if node.get("additionalProperties") is False:
            unknown = sorted(set(value) - set(props))
            if unknown:
                raise ParameterError(_join(path, unknown[0]),
                                     f"unknown key (allowed: {sorted(props)})")
        for key in node.get("required", ()):
            if key not in value:
                raise ParameterError(_join(path, key), "missing required key")
        if len(value) < node.get("minProperties", 0):
            raise ParameterError(where, f"must have at least {node['minProperties']} key(s)")
        for key, item in value.items():
            if key in props:
                _check(item, props[key], schema, _join(path, key))
