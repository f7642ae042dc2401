"""Gaits given by a formula in ``t``, parsed safely into a CasADi expression.

The text is parsed with :mod:`ast` and walked against a strict whitelist
(numbers, the name ``t``, constants ``pi`` and ``e``, ``+ - * / **``, unary
``+ -`` and a few elementary functions); nothing is ever evaluated by Python.
Derivatives are exact (CasADi automatic differentiation of the SX graph).
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from swimoc.gaits.base import MAX_DERIVATIVE, Gait, check_derivative

__all__ = ["Expression", "ALLOWED_FUNCTIONS", "build_sx", "constant_value"]

#: Functions callable from an expression (one positional argument each).
ALLOWED_FUNCTIONS = {
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "exp": ca.exp,
    "log": ca.log,
    "sqrt": ca.sqrt,
    "tanh": ca.tanh,
    "sinh": ca.sinh,
    "cosh": ca.cosh,
    "arctan": ca.atan,
    "atan": ca.atan,
    "abs": ca.fabs,
}
_CONSTANTS = {"pi": math.pi, "e": math.e}
_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}
_UNARY = {ast.UAdd: lambda a: a, ast.USub: lambda a: -a}
#: Bounds on an expression: characters, syntax-tree nodes (the CasADi graph and its derivatives grow with
#: them) and nesting depth.  Error messages quote at most ``_QUOTE`` characters of the text.
_MAX_LENGTH = 10_000
_MAX_NODES = 4_000
_MAX_DEPTH = 200
_QUOTE = 80
_CHECK_POINTS = 1024
_PERIODIC_RTOL = 1e-9
_MAP_CACHE_SIZE = 32


def _segment(text: str, node: ast.AST) -> str:
    seg = ast.get_source_segment(text, node)
    return seg if seg is not None else type(node).__name__


def _walk(node: ast.AST, text: str, t: ca.SX) -> ca.SX:
    """Translate one whitelisted AST node into CasADi SX (raise ValueError otherwise)."""
    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"expression: constant {_segment(text, node)!r} is not allowed (numbers only)")
        try:
            return ca.SX(float(value))
        except OverflowError:
            raise ValueError(f"expression: number {_segment(text, node)!r} is too large") from None
    if isinstance(node, ast.Name):
        if node.id == "t":
            return t
        if node.id in _CONSTANTS:
            return ca.SX(_CONSTANTS[node.id])
        raise ValueError(f"expression: unknown name {node.id!r} (only t, pi, e and functions are allowed)")
    if isinstance(node, ast.BinOp):
        op = _BINARY.get(type(node.op))
        if op is None:
            raise ValueError(f"expression: operator {type(node.op).__name__} in {_segment(text, node)!r} is not allowed")
        return op(_walk(node.left, text, t), _walk(node.right, text, t))
    if isinstance(node, ast.UnaryOp):
        op = _UNARY.get(type(node.op))
        if op is None:
            raise ValueError(f"expression: operator {type(node.op).__name__} in {_segment(text, node)!r} is not allowed")
        return op(_walk(node.operand, text, t))
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise ValueError(f"expression: call of {_segment(text, node.func)!r} is not allowed (only named functions)")
        name = node.func.id
        if name not in ALLOWED_FUNCTIONS:
            raise ValueError(
                f"expression: function {name!r} is not allowed (allowed: {', '.join(sorted(ALLOWED_FUNCTIONS))})"
            )
        if node.keywords:
            raise ValueError(f"expression: keyword arguments in call to {name!r} are not allowed")
        if len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
            raise ValueError(f"expression: function {name!r} takes exactly one argument")
        return ALLOWED_FUNCTIONS[name](_walk(node.args[0], text, t))
    if isinstance(node, ast.Attribute):
        raise ValueError(f"expression: attribute access '.{node.attr}' is not allowed")
    raise ValueError(f"expression: {type(node).__name__} {_segment(text, node)!r} is not allowed")


def build_sx(text: str, t: ca.SX) -> ca.SX:
    """Parse ``text`` (whitelisted syntax only) into a CasADi SX expression of the symbol ``t``.

    Raises
    ------
    ValueError
        On syntax errors or any token outside the whitelist (the message names it).
    """
    if not isinstance(text, str):
        raise ValueError(f"expression must be a string, got {type(text).__name__}")
    if not text.strip():
        raise ValueError("expression is empty")
    if len(text) > _MAX_LENGTH:
        raise ValueError(f"expression is too long ({len(text)} > {_MAX_LENGTH} characters)")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"expression: invalid syntax in {_quote(text)}: {exc.msg}") from None
    except (ValueError, RecursionError, MemoryError):
        raise ValueError(f"expression: cannot parse {_quote(text)}") from None
    _check_size(tree)
    try:
        return _walk(tree.body, text.strip(), t)
    except RecursionError:
        raise ValueError("expression is too deeply nested") from None


def _quote(text: str) -> str:
    """``repr`` of ``text``, shortened to about ``_QUOTE`` characters (error messages stay one short line)."""
    return repr(text) if len(text) <= _QUOTE else repr(text[:_QUOTE]) + f"... ({len(text)} characters)"


def _check_size(tree: ast.AST) -> None:
    """Refuse syntax trees with more than ``_MAX_NODES`` nodes or deeper than ``_MAX_DEPTH`` (iteratively)."""
    count, stack = 0, [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        count += 1
        if count > _MAX_NODES:
            raise ValueError(f"expression is too large (more than {_MAX_NODES} syntax nodes)")
        if depth > _MAX_DEPTH:
            raise ValueError(f"expression is too deeply nested (more than {_MAX_DEPTH} levels)")
        stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))


def constant_value(text: str) -> float:
    """Value of a constant expression such as ``pi/2`` (same whitelist, no ``t``)."""
    t = ca.SX.sym("t")
    expr = build_sx(text, t)
    if ca.depends_on(expr, t):
        raise ValueError(f"expected a constant, got an expression of t: {_quote(text)}")
    value = float(ca.Function("c", [t], [expr])(0.0))
    if not math.isfinite(value):
        raise ValueError(f"constant {_quote(text)} is not finite")
    return value


@dataclass(frozen=True)
class Expression(Gait):
    """A gait given by a formula in ``t``, e.g. ``sin(2*pi*t + 0.5*cos(2*pi*t))``.

    Allowed syntax: numbers, ``t``, ``pi``, ``e``, binary ``+ - * / **``,
    unary ``+ -`` and calls to ``sin cos tan exp log sqrt tanh sinh cosh
    arctan atan abs``.  Derivatives up to order 3 are exact (CasADi AD).

    Parameters
    ----------
    text : str
        The formula.

    Raises
    ------
    ValueError
        Disallowed syntax, a non-finite value or derivative on the cycle, or
        ``f^(k)(0) != f^(k)(1)`` (k = 0, 1, 2) beyond ``1e-9 * (1 + max|f^(k)|)``.
    """

    text: str
    _functions: tuple = field(init=False, repr=False, compare=False)
    _maps: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        t = ca.SX.sym("t")
        expr = build_sx(self.text, t)
        exprs = [expr]
        for _ in range(MAX_DERIVATIVE):
            exprs.append(ca.gradient(exprs[-1], t))
        functions = tuple(ca.Function(f"gait_d{k}", [t], [e]) for k, e in enumerate(exprs))
        object.__setattr__(self, "text", self.text.strip())
        object.__setattr__(self, "_functions", functions)
        object.__setattr__(self, "_maps", {})
        self._check_cycle()

    def _check_cycle(self) -> None:
        grid = np.arange(_CHECK_POINTS + 1) / _CHECK_POINTS  # includes t = 1
        for k in range(MAX_DERIVATIVE + 1):
            vals = self._eval(grid, k)
            bad = ~np.isfinite(vals)
            if np.any(bad):
                what = "value" if k == 0 else f"derivative {k}"
                raise ValueError(
                    f"expression {_quote(self.text)}: {what} is not finite at t={float(grid[np.argmax(bad)])!r}"
                )
            if k <= 2:
                scale = float(np.max(np.abs(vals)))
                if abs(vals[-1] - vals[0]) > _PERIODIC_RTOL * (1.0 + scale):
                    name = "f" + "'" * k
                    raise ValueError(
                        f"expression is not 1-periodic: {name}(0)={float(vals[0])!r} != {name}(1)={float(vals[-1])!r} "
                        f"in {_quote(self.text)}"
                    )

    def _eval(self, t: np.ndarray, derivative: int) -> np.ndarray:
        n = t.size
        if n == 0:
            return np.empty(0)
        key = (derivative, n)
        mapped = self._maps.get(key)
        if mapped is None:
            if len(self._maps) >= _MAP_CACHE_SIZE:
                self._maps.clear()
            mapped = self._functions[derivative].map(n)
            self._maps[key] = mapped
        return np.asarray(mapped(t.reshape(1, n))).reshape(n)

    def __reduce__(self):
        # rebuild from the text instead of pickling CasADi graphs and caches
        return (Expression, (self.text,))

    def casadi_function(self, derivative: int = 0) -> ca.Function:
        """The scalar CasADi Function ``t -> f^(k)(t)`` (not wrapped to [0, 1))."""
        return self._functions[check_derivative(derivative)]

    def to_dict(self) -> dict:
        """JSON-serialisable dict (kind ``"expr"``)."""
        return {"kind": "expr", "text": self.text}

    def spec(self) -> str:
        """``expr:<text>``."""
        return f"expr:{self.text}"
