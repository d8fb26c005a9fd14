"""Formulas of the audit as mathematics: sympy text -> LaTeX (Markdown) or MathML (HTML).

The audit stores expressions as sympy text (``alpha_dot*omega_z*(A - C)``). Names follow the
project's convention (:func:`split_name`): Greek names are letters, trailing ``_dot``,
``_bar``, ... are accents and ``_p``, ``_pp`` primes (``omega_x_bar_p`` is the tau-derivative
of the barred omega_x), and what stays after the first ``_`` is a subscript.
Every identifier not followed by ``(`` is a symbol (so ``gamma`` is not the Gamma function).

The mapping of a name to the paper's notation (``alpha_bar_p`` -> ᾱ′, ``omega_x_bar`` ->
ω̄ₓ) is :func:`notation`, the one place the LaTeX, MathML and prose renderings read
(:func:`latex`, :func:`mathml`, :func:`prose`). :func:`term_marks` finds the terms in which a
printed and a derived equation differ, which the renderings box (LaTeX ``\\boxed``) or mark
(MathML ``class="diff"``).
"""

from __future__ import annotations

import html
import re
import unicodedata
from typing import NamedTuple

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr
from sympy.printing.mathml import MathMLPresentationPrinter
from sympy.printing.pretty.pretty_symbology import greek_unicode

FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "sqrt": sp.sqrt,
             "Abs": sp.Abs, "log": sp.log}
ACCENTS = {  # name suffix -> (LaTeX command, mark over the letter in MathML, combining mark)
    "dot": ("\\dot", ".", "\u0307"), "ddot": ("\\ddot", "..", "\u0308"),
    "tilde": ("\\tilde", "~", "\u0303"), "bar": ("\\bar", "\u203e", "\u0304"),
    "hat": ("\\hat", "^", "\u0302"),
}
PRIMES = {"p": "\u2032", "pp": "\u2033"}  # name suffix -> prime mark (d/dtau)
ALIASES = {  # names the audit's prose and tables abbreviate -> the paper's symbol
    "eps": "epsilon", "wx": "omega_x", "wy": "omega_y", "wz": "omega_z",
    "Ix": "I_x", "Iy": "I_y", "Iz": "I_z",
}
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


class Notation(NamedTuple):
    """A name in the paper's notation: letter, accents over it, subscript, primes."""

    base: str  # a Latin letter or a Greek name ("omega")
    subscript: str  # "" when none
    accents: tuple[str, ...]  # keys of ACCENTS, innermost first
    primes: str  # "", "p" or "pp"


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


def notation(name: str) -> Notation:
    """The paper's notation of a sympy name (:func:`split_name`, :data:`ALIASES` applied;
    trailing digits of the base are a subscript, as sympy's printers set them: psi1 -> ψ₁)."""
    base, sub, accents, primes = split_name(name)
    if base in ALIASES and not sub:
        base, _, sub = ALIASES[base].partition("_")
    digits = re.fullmatch(r"([A-Za-z]+?)(\d+)", base)
    if digits and not sub and (len(digits[1]) == 1 or digits[1] in greek_unicode):
        base, sub = digits[1], digits[2]
    return Notation(base, ALIASES.get(sub, sub), tuple(accents), primes)


def _letter(base: str) -> str:
    return greek_unicode.get(base, base)


def text_name(name: str) -> str:
    """The name as text (HTML, which Markdown passes on): ``omega_x_bar`` ->
    ``ω̄<sub>x</sub>``, ``alpha_bar_p`` -> ``ᾱ′``."""
    n = notation(name)
    out = _letter(n.base) + "".join(ACCENTS[a][2] for a in n.accents)
    if n.subscript:
        sub = _letter(n.subscript) if n.subscript in greek_unicode else n.subscript
        out += f"<sub>{sub.replace('_', ',')}</sub>"
    return unicodedata.normalize("NFC", out + PRIMES.get(n.primes, ""))


def _latex_name(sym: sp.Symbol) -> str:
    n = notation(sym.name)
    tex = sp.latex(sp.Symbol(n.base))
    for a in n.accents:
        tex = f"{ACCENTS[a][0]}{{{tex}}}"
    tex += "'" * len(n.primes)
    return f"{tex}_{{{_sub_latex(n.subscript)}}}" if n.subscript else tex


def _sub_latex(sub: str) -> str:
    """A subscript: a Greek or plain name as a symbol, anything else (x2, bar_x) as text."""
    return sp.latex(sp.Symbol(sub)) if sub.isalpha() else sub.replace("_", ",")


def terms(expr: sp.Basic) -> list[sp.Basic]:
    """The terms a formula is set with, in display order (one term if not a sum)."""
    return list(expr.as_ordered_terms()) if isinstance(expr, sp.Add) else [expr]


ABBREVIATIONS = {  # names the derivation displays for longer expressions (derivation.D, D_bar)
    "D": "I_x - I_z", "D_bar": "I_x_bar - I_z_bar",
}


def _cos_squares(expr: sp.Basic) -> sp.Basic:
    """cos(u)**n written with sin(u)**2 = 1 - cos(u)**2 removed: cos(u)**(n mod 2) times
    (1 - sin(u)**2)**(n div 2), so that equal trigonometric polynomials expand alike."""
    def is_cos_power(e):
        return e.is_Pow and isinstance(e.base, sp.cos) and e.exp.is_Integer and e.exp >= 2

    def rewrite(e):
        n = int(e.exp)
        return (1 - sp.sin(e.base.args[0]) ** 2) ** (n // 2) * e.base ** (n % 2)

    return expr.replace(is_cos_power, rewrite)


def _monomials(expr: sp.Basic) -> set:
    """The monomials (numeric factor dropped) of the expanded expression, with
    :data:`ABBREVIATIONS` written out and cos² as 1 - sin²; none for zero."""
    subs = {sp.Symbol(k): parse(v) for k, v in ABBREVIATIONS.items()}
    subs = {k: v for k, v in subs.items() if k in expr.free_symbols}
    e = sp.expand(_cos_squares(sp.expand(expr.xreplace(subs))))
    return set() if e == 0 else set(e.as_coefficients_dict())


def term_marks(printed: sp.Basic, derived: sp.Basic) -> tuple[set[int], set[int]]:
    """Which terms (indices into :func:`terms`) of each side carry the difference.

    A term is marked when its expansion shares a monomial with the expansion of
    printed - derived: a term missing on one side, a changed sign or factor marks the term on
    both sides; regrouping the same monomials marks nothing.
    """
    residual = _monomials(printed - derived)
    return tuple({i for i, t in enumerate(terms(e)) if _monomials(t) & residual}
                 for e in (printed, derived))


LINE_CHARS = 60  # a long sum is set on lines of about this size (sympy text)


def _lines(items: list) -> list[list]:
    """Consecutive (index, term) items grouped greedily into lines of at most LINE_CHARS."""
    lines, width = [[]], 0
    for item in items:
        w = len(str(item[1]))
        if lines[-1] and width + w > LINE_CHARS:
            lines.append([])
            width = 0
        lines[-1].append(item)
        width += w
    return lines


def _signed(expr: sp.Basic, first: bool) -> tuple[str, sp.Basic]:
    """(sign, magnitude) of a term: '-' / '+' ('' for a positive first term)."""
    if expr.could_extract_minus_sign():
        return "-", -expr
    return ("" if first else "+"), expr


def latex(expr: sp.Basic, marks: set[int] = frozenset(), display: bool = False) -> str:
    """LaTeX of ``expr`` in the paper's notation; the terms in ``marks`` boxed.

    With ``display`` a long sum is set as an ``aligned`` block of lines (:data:`LINE_CHARS`),
    each after the first starting with its sign.
    """
    names = {s: _latex_name(s) for s in expr.free_symbols}
    if not marks and not display:
        return sp.latex(expr, symbol_names=names)
    lines = _lines(list(enumerate(terms(expr)))) if display else [list(enumerate(terms(expr)))]
    out = []
    for row, line in enumerate(lines):
        cells = []
        for col, (i, t) in enumerate(line):
            sign, mag = _signed(t, row == col == 0)
            tex = f"{sign} {sp.latex(mag, symbol_names=names)}".strip()
            cells.append(f"\\boxed{{{tex}}}" if i in marks else tex)
        out.append(" ".join(cells))
    if len(out) == 1:
        return out[0]
    return "\\begin{aligned}&" + " \\\\ &".join(out) + "\\end{aligned}"


class _MathML(MathMLPresentationPrinter):
    """Presentation MathML of :func:`notation`: accents, subscripts and primes."""

    def _el(self, tag: str, *children, text: str | None = None):
        node = self.dom.createElement(tag)
        if text is not None:
            node.appendChild(self.dom.createTextNode(text))
        for c in children:
            node.appendChild(c)
        return node

    def _print_Symbol(self, sym, style="plain"):
        n = notation(sym.name)
        node = super()._print_Symbol(sp.Symbol(n.base), style)
        for a in n.accents:
            node = self._el("mover", node, self._el("mo", text=ACCENTS[a][1]))
        sub_node = None
        if n.subscript:
            sub_node = (super()._print_Symbol(sp.Symbol(n.subscript), style)
                        if n.subscript.isalpha()
                        else self._el("mi", text=n.subscript.replace("_", ",")))
        prime = self._el("mo", text=PRIMES[n.primes]) if n.primes else None
        if sub_node is not None and prime is not None:
            return self._el("msubsup", node, sub_node, prime)
        if sub_node is not None:
            return self._el("msub", node, sub_node)
        if prime is not None:
            return self._el("msup", node, prime)
        return node


SIGN_MATHML = {"-": "<mo>&#8722;</mo>", "+": "<mo>+</mo>", "": ""}


def mathml(expr: sp.Basic, display: bool = False, marks: set[int] = frozenset()) -> str:
    """A complete <math> element (inline, or block when ``display``); the terms in
    ``marks`` wrapped in ``<mrow class="diff">``.

    A long sum in display is set as a left-aligned table of lines (:func:`_lines`), each line
    after the first starting with its sign: the whole expression, on lines a page can hold.
    """
    printer = _MathML()
    items = list(enumerate(terms(expr)))
    lines = _lines(items) if display else [items]
    if len(lines) == 1 and not marks:
        body = printer.doprint(expr)
    else:
        rows = []
        for row, line in enumerate(lines):
            cells = []
            for col, (i, t) in enumerate(line):
                sign, mag = _signed(t, row == col == 0)
                cell = SIGN_MATHML[sign] + printer.doprint(mag)
                cells.append(f'<mrow class="diff">{cell}</mrow>' if i in marks else cell)
            rows.append(f"<mrow>{''.join(cells)}</mrow>")
        body = (rows[0] if len(rows) == 1 else '<mtable columnalign="left">'
                + "".join(f"<mtr><mtd>{r}</mtd></mtr>" for r in rows) + "</mtable>")
    mode = "block" if display else "inline"
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="{mode}">{body}</math>'


def markdown_math(text: str) -> str:
    """``$LaTeX$`` for an expression; the whole text as code when it is not one."""
    expr = parse(text)
    return f"${latex(expr)}$" if expr is not None else f"`{' '.join(text.split())}`"


def github_slug(title: str) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces as -."""
    return re.sub(r"[^\w\- ]", "", title.strip().lower()).replace(" ", "-")


def markdown_display(expr: sp.Basic, marks: set[int] = frozenset()) -> str:
    """A display formula for GitHub Markdown: a fenced ``math`` block (never in a table)."""
    return f"```math\n{latex(expr, marks, display=True)}\n```"


def markdown_pair(printed: str, derived: str) -> str:
    """A printed and a derived formula (sympy text), one above the other, the terms in which
    they differ boxed (:func:`term_marks`); a side that is no formula as code."""
    p, d = parse(printed), parse(derived)
    if p is None or d is None:
        return f"printed: {markdown_math(printed)}; derived: {markdown_math(derived)}"
    mp, md = term_marks(p, d)
    return (f"**printed**:\n\n{markdown_display(p, mp)}\n\n"
            f"**derived**:\n\n{markdown_display(d, md)}")


# -- prose: names and products in the audit's sentences, in the paper's notation ----------
_PRODUCT = re.compile(r"[A-Za-z0-9_.]+(?:\*\*?[A-Za-z0-9_.]+)+|[A-Za-z_][A-Za-z0-9_]*")
_SHORT_SUBSCRIPT = re.compile(r"[A-Za-z0-9]{1,2}")
MARKDOWN_SPECIALS = re.compile(r"([\\`*_|\[\]])")


def markdown_escape(text: str) -> str:
    """Text for Markdown (a table cell too): every character Markdown would read as markup
    escaped, and &, <, > as HTML entities, so sympy text like a*b_c stays literal."""
    return MARKDOWN_SPECIALS.sub(r"\\\1", html.escape(text, quote=False))


def is_notation(name: str) -> bool:
    """True when ``name`` reads as a symbol of the paper rather than a word or a code name:
    one letter or a Greek name, with accents, primes or a short subscript (``C_bar``,
    ``omega_x``, ``eps``; not ``printed_eom_drift``, ``D``)."""
    n = notation(name)
    letter = len(n.base) == 1 or n.base in greek_unicode
    sub = (not n.subscript or n.subscript in greek_unicode
           or _SHORT_SUBSCRIPT.fullmatch(n.subscript) is not None)
    return (letter and sub and bool(n.subscript or n.accents or n.primes)
            or (n.base in greek_unicode and not n.subscript))


_ATOM = re.compile(r"-?(?:[A-Za-z_][A-Za-z0-9_]*'*|\d+(?:\.\d+)?)")
_OPERATOR = re.compile(r"\*\*|\*|/| \+ | - |\+|-")


def _group_end(text: str, i: int) -> int | None:
    """End of the parenthesised group opening at ``text[i]``; None if it does not close."""
    depth = 0
    for j in range(i, len(text)):
        depth += {"(": 1, ")": -1}.get(text[j], 0)
        if depth == 0:
            return j + 1
    return None


def _atom_end(text: str, i: int) -> int:
    """End of a name, number, call or group at ``i`` (``i`` when there is none)."""
    m = _ATOM.match(text, i)
    j = m.end() if m else i
    if text.startswith("(", j):
        k = _group_end(text, j)
        if k is not None:
            return k
    return j


def _expression_end(text: str, i: int) -> int:
    """End of the longest run of atoms joined by operators starting at ``i`` with a name or a
    number (a bare group is prose's own parenthesis: its inside is looked at instead)."""
    if _ATOM.match(text, i) is None:
        return i
    end = _atom_end(text, i)
    while end > i:
        op = _OPERATOR.match(text, end)
        nxt = _atom_end(text, op.end()) if op else end
        if not op or nxt == op.end():
            break
        end = nxt
    return end


def _mathlike(name: str) -> bool:
    return is_notation(name) or len(name) == 1 or name in FUNCTIONS


def _formula_in_prose(span: str) -> sp.Basic | None:
    """The formula a span of prose is: an operator or a call, every name a symbol of the paper
    or a function, one at least a symbol with accent, subscript or a Greek letter (so
    'Eqs 7-11', 'T+V' and 'printed - derived' stay prose). A trailing ' is a prime."""
    span = re.sub(r"(\w)''", r"\1_pp", span)
    span = re.sub(r"(\w)'", r"\1_p", span)
    names = _IDENT.findall(span)
    if (not any(c in span for c in "*/+-(") or not all(_mathlike(n) for n in names)
            or not any(is_notation(n) for n in names)):
        return None
    return parse(span)


def prose(text: str, math=None, escape=markdown_escape) -> str:
    """A sentence of the audit with its formulas (``alpha_bar_p*omega_z_bar``,
    ``1 - C_bar``) and symbol names (:func:`is_notation`) in the paper's notation, the rest
    passed to ``escape``. Whitespace is collapsed.

    ``math(expr)`` typesets a formula (inline LaTeX or MathML); without it a formula is set
    as text (:func:`text_name`, ``·`` for ``*``, powers as superscripts). Single names are
    always text.
    """
    text = " ".join(str(text).split())
    out, plain, i = [], [], 0
    while i < len(text):
        boundary = i == 0 or not (text[i - 1].isalnum() or text[i - 1] in "_.")
        end = _expression_end(text, i) if boundary else i
        expr = _formula_in_prose(text[i:end]) if end > i else None
        if expr is not None:
            rendered = math(expr) if math is not None else _text_formula(text[i:end])
        else:
            m = _IDENT.match(text, i) if boundary else None
            if m is None or not is_notation(m.group(0)):
                plain.append(text[i] if m is None else m.group(0))
                i += 1 if m is None else len(m.group(0))
                continue
            rendered, end = text_name(m.group(0)), m.end()
        out += [escape("".join(plain)), rendered]
        plain, i = [], end
    out.append(escape("".join(plain)))
    return "".join(out)


def _text_formula(span: str) -> str:
    """``alpha**2*omega_x`` -> ``α<sup>2</sup>·ω<sub>x</sub>``."""
    def name(m):
        return text_name(m.group(0)) if is_notation(m.group(0)) else m.group(0)

    span = re.sub(r"\*\*([A-Za-z0-9.]+)", r"<sup>\1</sup>", span)
    return _IDENT.sub(name, span).replace("*", "\u00b7")
