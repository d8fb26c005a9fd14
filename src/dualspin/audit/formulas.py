"""Formulas of the audit as mathematics: sympy text -> LaTeX (Markdown) or MathML (HTML).

The audit stores expressions as sympy text (``alpha_dot*omega_z*(A - C)``). Names follow the
project's convention (:func:`split_name`): Greek names are letters, trailing ``_dot``,
``_bar``, ... are accents and ``_p``, ``_pp`` primes (``omega_x_bar_p`` is the tau-derivative
of the barred omega_x), and what stays after the first ``_`` is a subscript.
Every identifier not followed by ``(`` is a symbol (so ``gamma`` is not the Gamma function).
"""

from __future__ import annotations

import re

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr
from sympy.printing.mathml import MathMLPresentationPrinter

FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "sqrt": sp.sqrt,
             "Abs": sp.Abs, "log": sp.log}
ACCENTS = {  # name suffix -> (LaTeX command, mark set over the letter in MathML)
    "dot": ("\\dot", "."), "ddot": ("\\ddot", ".."), "tilde": ("\\tilde", "~"),
    "bar": ("\\bar", "\u203e"), "hat": ("\\hat", "^"),
}
PRIMES = {"p": "\u2032", "pp": "\u2033"}  # name suffix -> prime mark (d/dtau)
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def parse(text: str) -> sp.Basic | None:
    """The expression in ``text``; None if it is not one sympy expression."""
    names = {n: sp.Symbol(n) for n in _IDENT.findall(text) if n not in FUNCTIONS}
    try:
        expr = parse_expr(text, local_dict=names | FUNCTIONS)
    except (SyntaxError, TypeError, ValueError, AttributeError, sp.SympifyError):
        return None
    return expr if isinstance(expr, sp.Basic) else None


def split_name(name: str) -> tuple[str, str, list[str], str]:
    """(base, subscript, accents, primes): 'omega_x_bar_p' -> ('omega', 'x', ['bar'], 'p').

    Trailing ``_dot``, ``_ddot``, ``_tilde``, ``_bar``, ``_hat`` are accents, ``_p``, ``_pp``
    primes; what stays between the base and them is the subscript.
    """
    tokens = name.split("_")
    accents, primes = [], ""
    while len(tokens) > 1 and (tokens[-1] in ACCENTS or tokens[-1] in PRIMES):
        tok = tokens.pop()
        if tok in PRIMES:
            primes = tok
        else:
            accents.insert(0, tok)
    return tokens[0], "_".join(tokens[1:]), accents, primes


def _latex_name(sym: sp.Symbol) -> str:
    base, sub, accents, primes = split_name(sym.name)
    tex = sp.latex(sp.Symbol(base))
    for a in accents:
        tex = f"{ACCENTS[a][0]}{{{tex}}}"
    tex += "'" * len(primes)
    return f"{tex}_{{{_sub_latex(sub)}}}" if sub else tex


def _sub_latex(sub: str) -> str:
    """A subscript: a Greek or plain name as a symbol, anything else (x2, bar_x) as text."""
    return sp.latex(sp.Symbol(sub)) if sub.isalpha() else sub.replace("_", ",")


def latex(expr: sp.Basic) -> str:
    return sp.latex(expr, symbol_names={s: _latex_name(s) for s in expr.free_symbols})


class _MathML(MathMLPresentationPrinter):
    """Presentation MathML with the accents, subscripts and primes of :func:`split_name`."""

    def _el(self, tag: str, *children, text: str | None = None):
        node = self.dom.createElement(tag)
        if text is not None:
            node.appendChild(self.dom.createTextNode(text))
        for c in children:
            node.appendChild(c)
        return node

    def _print_Symbol(self, sym, style="plain"):
        base, sub, accents, primes = split_name(sym.name)
        node = super()._print_Symbol(sp.Symbol(base), style)
        for a in accents:
            node = self._el("mover", node, self._el("mo", text=ACCENTS[a][1]))
        sub_node = None
        if sub:
            sub_node = (super()._print_Symbol(sp.Symbol(sub), style) if sub.isalpha()
                        else self._el("mi", text=sub.replace("_", ",")))
        prime = self._el("mo", text=PRIMES[primes]) if primes else None
        if sub_node is not None and prime is not None:
            return self._el("msubsup", node, sub_node, prime)
        if sub_node is not None:
            return self._el("msub", node, sub_node)
        if prime is not None:
            return self._el("msup", node, prime)
        return node


LINE_CHARS = 60  # MathML does not break lines: a long sum is set on lines of about this size


def _lines(terms: list) -> list[list]:
    """Consecutive terms grouped greedily into lines of at most LINE_CHARS (sympy text)."""
    lines, width = [[]], 0
    for t in terms:
        w = len(str(t))
        if lines[-1] and width + w > LINE_CHARS:
            lines.append([])
            width = 0
        lines[-1].append(t)
        width += w
    return lines


def mathml(expr: sp.Basic, display: bool = False) -> str:
    """A complete <math> element (inline, or block when ``display``).

    A long sum is set as a left-aligned table of lines (:func:`_lines`), each line after the
    first starting with its sign: the whole expression, on lines a page can hold.
    """
    printer = _MathML()
    terms = expr.as_ordered_terms() if isinstance(expr, sp.Add) else [expr]
    lines = _lines(terms)
    if len(lines) == 1:
        body = printer.doprint(expr)
    else:
        rows = []
        for i, line in enumerate(lines):
            cells = []
            for j, t in enumerate(line):
                neg = t.could_extract_minus_sign()
                sign = "<mo>&#8722;</mo>" if neg else ("<mo>+</mo>" if i + j else "")
                cells.append(sign + printer.doprint(-t if neg else t))
            rows.append(f"<mtr><mtd><mrow>{''.join(cells)}</mrow></mtd></mtr>")
        body = f'<mtable columnalign="left">{"".join(rows)}</mtable>'
    mode = "block" if display else "inline"
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="{mode}">{body}</math>'


def markdown_math(text: str) -> str:
    """``$LaTeX$`` for an expression; the whole text as code when it is not one."""
    expr = parse(text)
    return f"${latex(expr)}$" if expr is not None else f"`{' '.join(text.split())}`"
