"""Safe parsing of expressions from a system file: data, never code.

``sympy.sympify`` and ``parse_expr`` evaluate Python, so a file containing
``__import__('os').system(...)`` would run it. Here an expression is first parsed into a
Python syntax tree and checked node by node: numbers, declared names, + − × / and
powers, and calls of a short list of functions (:data:`FUNCTIONS`), nothing else; at
most :data:`MAX_LENGTH` characters; a power of a constant has a literal exponent of at
most :data:`MAX_EXPONENT` and no constant power inside its base, so ``9**9**9**9`` cannot
hang. The sympy expression is then built from the checked tree by this module, never by
``eval``. Decimal literals become exact rationals (0.4 is 2/5), so the symbolic checks of
Theorem 3.3 stay exact.

Names in a file: a state ``q`` and its derivatives ``q__1``, ``q__2``, … (q^(1), q^(2));
the target ``ystar1``, ``ystar1__1``, … (y*_1, y*_1^(1)); parameters by their own names;
``pi`` and ``E``.
"""

from __future__ import annotations

import ast

import sympy as sp

from .errors import SymbolicSystemError

__all__ = ["parse_expression", "jet_names", "state_jet_names", "FUNCTIONS", "MAX_LENGTH",
           "MAX_EXPONENT", "UnsafeExpressionError"]

MAX_LENGTH = 2000
MAX_EXPONENT = 100
FUNCTIONS = {"sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "exp": sp.exp, "log": sp.log,
             "sqrt": sp.sqrt, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh,
             "atan": sp.atan, "asin": sp.asin, "acos": sp.acos, "Abs": sp.Abs}
CONSTANTS = {"pi": sp.pi, "E": sp.E}
_BINARY = {ast.Add: sp.Add, ast.Sub: lambda a, b: a - b, ast.Mult: sp.Mul,
           ast.Div: lambda a, b: a / b, ast.Pow: sp.Pow}


class UnsafeExpressionError(SymbolicSystemError):
    """An expression of a system file that is not plain arithmetic of declared names."""


def state_jet_names(jet) -> dict:
    """The file spelling of the state jet (:func:`theory.system.jet_symbols`): ``q``,
    ``q__1``, … for q, q^(1), …

    Parameters
    ----------
    jet : list of lists of sympy.Symbol
        The state jet, row k the k-th derivatives.

    Returns
    -------
    dict
        File spelling → sympy symbol.
    """
    return {(sym.name.split("^")[0] if k == 0 else f"{sym.name.split('^')[0]}__{k}"): sym
            for k, row in enumerate(jet) for sym in row}


def jet_names(system) -> dict:
    """The file spelling of every jet symbol of a :class:`TrackingSystem`: ``q``, ``q__1``, …
    and ``ystar1``, ``ystar1__1``, …

    Parameters
    ----------
    system : TrackingSystem
        The system.

    Returns
    -------
    dict
        File spelling → sympy symbol.
    """
    out = state_jet_names(system.x)
    for k, row in enumerate(system.y_star):
        for i, sym in enumerate(row):
            out[f"ystar{i + 1}" if k == 0 else f"ystar{i + 1}__{k}"] = sym
    return out


def _fail(field, text, why):
    raise UnsafeExpressionError(f"{field}: {why} in {text[:80]!r}"
                                + ("…" if len(text) > 80 else ""))


def _has_name(node) -> bool:
    return any(isinstance(n, ast.Name) for n in ast.walk(node))


def _literal_exponent(node):
    """The value of a literal exponent (a number, optionally negated), else None."""
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        v = _literal_exponent(node.operand)
        return None if v is None else (-v if isinstance(node.op, ast.USub) else v)
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return node.value
    return None


def _check(node, names, field, text):
    """Refuse anything but arithmetic of numbers, declared names and whitelisted calls."""
    for n in ast.walk(node):
        if isinstance(n, (ast.Expression, ast.Load, ast.operator, ast.unaryop)):
            if isinstance(n, ast.operator) and type(n) not in _BINARY:
                _fail(field, text, f"operator {type(n).__name__} is not allowed")
            if isinstance(n, ast.unaryop) and not isinstance(n, (ast.USub, ast.UAdd)):
                _fail(field, text, f"operator {type(n).__name__} is not allowed")
            continue
        if isinstance(n, ast.BinOp):
            if isinstance(n.op, ast.Pow) and not _has_name(n.left):
                v = _literal_exponent(n.right)
                if v is None or abs(v) > MAX_EXPONENT:
                    _fail(field, text, f"a power of a constant needs a literal exponent of "
                                       f"at most {MAX_EXPONENT}")
                if any(isinstance(m, ast.BinOp) and isinstance(m.op, ast.Pow)
                       for m in ast.walk(n.left)):
                    _fail(field, text, "a tower of constant powers is not allowed")
            continue
        if isinstance(n, ast.UnaryOp):
            continue
        if isinstance(n, ast.Constant):
            if type(n.value) not in (int, float):
                _fail(field, text, f"only numbers are allowed as literals, got {n.value!r}")
            continue
        if isinstance(n, ast.Name):
            if n.id not in names and n.id not in FUNCTIONS and n.id not in CONSTANTS:
                _fail(field, text, f"name {n.id!r} is not declared (states and their "
                                   f"derivatives q__1 …, targets ystar1 …, parameters)")
            continue
        if isinstance(n, ast.Call):
            if not isinstance(n.func, ast.Name) or n.func.id not in FUNCTIONS:
                what = n.func.id if isinstance(n.func, ast.Name) else "an expression"
                _fail(field, text, f"calling {what} is not allowed (allowed: "
                                   f"{', '.join(sorted(FUNCTIONS))})")
            if n.keywords or len(n.args) != 1 or any(isinstance(a, ast.Starred)
                                                      for a in n.args):
                _fail(field, text, f"{n.func.id} takes exactly one plain argument")
            continue
        _fail(field, text, f"{type(n).__name__} is not allowed (only arithmetic)")


def _build(node, names, text):
    if isinstance(node, ast.Expression):
        return _build(node.body, names, text)
    if isinstance(node, ast.Constant):
        if isinstance(node.value, int):
            return sp.Integer(node.value)
        return sp.Rational(ast.get_source_segment(text, node) or repr(node.value))
    if isinstance(node, ast.Name):
        if node.id in names:
            return names[node.id]
        return CONSTANTS[node.id]
    if isinstance(node, ast.UnaryOp):
        v = _build(node.operand, names, text)
        return -v if isinstance(node.op, ast.USub) else v
    if isinstance(node, ast.BinOp):
        return _BINARY[type(node.op)](_build(node.left, names, text),
                                      _build(node.right, names, text))
    if isinstance(node, ast.Call):
        return FUNCTIONS[node.func.id](_build(node.args[0], names, text))
    raise AssertionError(f"unchecked node {type(node).__name__}")   # _check refused it


def parse_expression(text, names: dict, field: str = "expression") -> sp.Expr:
    """A sympy expression from ``text`` (a string or a number), using only ``names``
    (file spelling → sympy object), :data:`FUNCTIONS` and pi, E.

    Parameters
    ----------
    text : str or number
        The expression as written in the file.
    names : dict
        The names the expression may use (file spelling → sympy object).
    field : str
        The field of the file, for the message.

    Returns
    -------
    sympy.Expr

    Raises
    ------
    UnsafeExpressionError
        Naming ``field`` and what is not allowed; nothing of ``text`` is executed.

    Examples
    --------
    A file's drift, and a text that tries to call something:

    >>> import sympy as sp
    >>> x, dx = sp.symbols("x dx")
    >>> parse_expression("-sin(x) - 0.4*dx", {"x": x, "dx": dx})
    -2*dx/5 - sin(x)
    >>> parse_expression("__import__('os')", {"x": x}, field="drift")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    theory.parse.UnsafeExpressionError: drift: calling __import__ is not allowed (allowed: ...
    """
    if isinstance(text, bool):
        raise UnsafeExpressionError(f"{field}: expected an expression, got {text!r}")
    if isinstance(text, (int, float)):
        text = repr(text)
    if not isinstance(text, str):
        raise UnsafeExpressionError(f"{field}: expected an expression as a string, got "
                                    f"{type(text).__name__}")
    if len(text) > MAX_LENGTH:
        raise UnsafeExpressionError(f"{field}: {len(text)} characters; at most {MAX_LENGTH}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise UnsafeExpressionError(f"{field}: not an expression ({exc.msg}) in "
                                    f"{text[:80]!r}") from None
    _check(tree, names, field, text)
    return _build(tree, names, text.strip())
