"""The one YAML loader (case files, design specs, the pipeline's config): YAML 1.2 core
schema, bounded reads, aliases and nesting under limits, bounded quoting in messages."""

from __future__ import annotations

import math
import os
import re

import pytest

from dualspin.errors import OutOfRange, ParameterError, quote
from dualspin.io import MAX_YAML_BYTES, MAX_YAML_DEPTH, parse_yaml, read_input, read_yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


def value(text: str):
    return parse_yaml(f"a: {text}\n".encode(), "t.yaml")["a"]


@pytest.mark.parametrize(("text", "expected"), [
    ("0300", 300),  # YAML 1.1 (PyYAML's safe_load): octal 192
    ("0o454", 300),  # 1.1: a string
    ("0x1F", 31),
    ("+12", 12),
    ("5:00", "5:00"),  # 1.1: sexagesimal 300
    ("on", "on"), ("yes", "yes"), ("No", "No"),  # 1.1: booleans
    ("true", True), ("FALSE", False),
    ("1e-2", 0.01), ("1E3", 1000.0), (".5", 0.5), ("1.", 1.0),  # 1.1: 1e-2, 1E3 strings
    ("1_000", "1_000"),  # 1.1: 1000
    ("2001-12-14", "2001-12-14"),  # 1.1: a date
    ("~", None), ("null", None), ("", None),
])
def test_core_schema_scalars(text, expected):
    got = value(text)
    assert got == expected and type(got) is type(expected)


def test_merge_key_is_a_plain_key():
    assert parse_yaml(b"<<: {b: 1}\n", "t.yaml") == {"<<": {"b": 1}}


# The core schema's tag resolution (YAML 1.2.2, section 10.3.2), written out from the spec
CORE_INT = re.compile(r"[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+")
CORE_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?")
plain = st.text(alphabet="0123456789abcdefoxEeINnTtrulsF.+-_:~", min_size=1, max_size=12)


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(plain)
def test_property_core_schema_plain_scalars(text):
    """Any plain scalar resolves as the core schema says: int, float, bool, null or else
    the string itself, never a YAML 1.1 reading."""
    try:
        got = value(text)
    except ParameterError:
        return  # not a plain scalar at all (': ' or a leading '-' sequence indicator, ...)
    if text in ("~", "null", "Null", "NULL"):
        assert got is None
    elif text in ("true", "True", "TRUE", "false", "False", "FALSE"):
        assert got is (text.lower() == "true")
    elif CORE_INT.fullmatch(text):
        base = {"0o": 8, "0x": 16}.get(text[:2], 10)
        assert got == int(text[2:] if base != 10 else text, base) and type(got) is int
    elif CORE_FLOAT.fullmatch(text):
        assert type(got) is float and got == float(text)
    elif re.fullmatch(r"[-+]?\.(inf|Inf|INF)", text):
        assert got == (-math.inf if text[0] == "-" else math.inf)
    elif re.fullmatch(r"\.(nan|NaN|NAN)", text):
        assert math.isnan(got)
    elif isinstance(got, str):
        assert got == text.strip()
    else:  # e.g. '- 1' is a sequence, '~~' a string
        assert not isinstance(got, int | float)


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
@given(st.one_of(st.integers(-10**300, 10**300), st.floats(allow_nan=False)))
def test_property_numbers_round_trip(number):
    """A number written as Python writes it reads back equal (ints exactly)."""
    got = value(repr(number).replace("inf", ".inf"))
    assert got == number and type(got) is type(number)


@pytest.mark.parametrize("text", ["9" * 401, "1e999", "-1e400", "1e-400", "0x" + "f" * 300])
def test_out_of_range_numbers_stay_text(text):
    got = value(text)
    assert isinstance(got, OutOfRange) and got == text


def test_nesting_limit():
    deep = b"x: " + b"[" * 1000 + b"]" * 1000  # a RecursionError before
    with pytest.raises(ParameterError, match=f"nested deeper than {MAX_YAML_DEPTH} levels"):
        parse_yaml(deep, "t.yaml")
    ok = b"x: " + b"[" * (MAX_YAML_DEPTH - 1) + b"]" * (MAX_YAML_DEPTH - 1)
    assert parse_yaml(ok, "t.yaml")


def _bomb(levels: int) -> str:
    text = 'a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n'
    for i in range(1, levels):
        text += f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]\n"
    return text


def test_alias_bomb_refused_small_aliases_kept():
    with pytest.raises(ParameterError, match="aliases expand to more than"):
        parse_yaml(_bomb(9).encode(), "t.yaml")
    assert len(parse_yaml(_bomb(3).encode(), "t.yaml")["a2"]) == 9


def test_recursive_alias_and_alias_chains():
    with pytest.raises(ParameterError, match="recursive alias"):
        parse_yaml(b"a: &a [*a]\n", "t.yaml")
    chain = "".join(f"- &a{i} [{'*a' + str(i - 1) if i else 1}]\n" for i in range(100))
    with pytest.raises(ParameterError, match="aliases expand to nesting deeper"):
        parse_yaml(chain.encode(), "t.yaml")


def test_duplicate_and_unhashable_keys():
    with pytest.raises(ParameterError, match=r"t.yaml:2:1: found duplicate key 'a'"):
        parse_yaml(b"a: 1\na: 2\n", "t.yaml")
    with pytest.raises(ParameterError, match="unhashable key"):
        parse_yaml(b"? [1]\n: 2\n", "t.yaml")


def test_special_files_refused_at_once(tmp_path):
    fifo = tmp_path / "case.yaml"
    os.mkfifo(fifo)  # nobody writes: a blocking read would never return
    for path in (fifo, "/dev/zero", tmp_path):
        with pytest.raises(ParameterError, match="cannot read: is "):
            read_input(path)


def test_size_limit(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("spacecraft: {A: 1}\nextra: [" + "1," * MAX_YAML_BYTES + "1]\n")
    with pytest.raises(ParameterError, match="is larger than 64 KiB"):
        read_yaml(big)


def test_quote_is_bounded():
    a = ["lol"] * 9
    for _ in range(30):  # 9**30 leaves if expanded
        a = [a] * 9
    assert len(quote(a)) <= 60
    assert len(quote("x" * 2_000_000)) <= 60
    assert quote("short") == "'short'"
