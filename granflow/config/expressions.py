"""A small, safe expression language for config checks (``checks[].expected``).

Allowed: numbers, + - * / ** %, comparisons, ``not``/``and``/``or``, conditional expressions,
calls of whitelisted functions (math, min/max/abs, granflow.analysis.analytic), config values
by attribute and index (``materials.ball.friction``, ``particles[0].vx``,
``damping[0].beta_n``) and derived run values (``derived.mass[0]``, ``derived.dt``,
``derived.duration``, ``derived.t_crit``). Nothing else (no attribute of Python objects, no
imports) can be reached.
"""
from __future__ import annotations

import ast
import math
import operator

from granflow.analysis import analytic

_FUNCS = {name: getattr(math, name) for name in (
    "sqrt", "exp", "log", "sin", "cos", "tan", "atan", "atan2", "pi", "hypot", "floor", "ceil")}
_FUNCS.update(min=min, max=max, abs=abs, float=float)
_FUNCS.update({name: getattr(analytic, name) for name in dir(analytic)
               if not name.startswith("_") and callable(getattr(analytic, name))
               and getattr(getattr(analytic, name), "__module__", "") == analytic.__name__})
_BIN = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
        ast.Div: operator.truediv, ast.Pow: operator.pow, ast.Mod: operator.mod}
_CMP = {ast.Lt: operator.lt, ast.LtE: operator.le, ast.Gt: operator.gt, ast.GtE: operator.ge,
        ast.Eq: operator.eq, ast.NotEq: operator.ne}


class ExpressionError(ValueError):
    pass


def evaluate(text: str, names: dict) -> float:
    """Evaluate ``text`` with ``names`` (nested dicts/lists) and the whitelisted functions."""
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"cannot parse '{text}': {exc.msg}") from None
    return _eval(tree.body, names, text)


def _eval(node, names, text):  # noqa: C901 - a flat dispatch on node types
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float | bool | str):
        return node.value
    if isinstance(node, ast.Name):
        if node.id in names:
            return names[node.id]
        if node.id in _FUNCS:
            return _FUNCS[node.id]
        if node.id in ("True", "False"):
            return node.id == "True"
        raise ExpressionError(f"'{text}': unknown name '{node.id}' (config sections: "
                              f"{', '.join(sorted(names))}; functions: {', '.join(sorted(_FUNCS))})")
    if isinstance(node, ast.Attribute):
        base = _eval(node.value, names, text)
        if isinstance(base, dict) and node.attr in base:
            return base[node.attr]
        raise ExpressionError(f"'{text}': no key '{node.attr}' here"
                              + (f" (keys: {', '.join(map(str, base))})" if isinstance(base, dict)
                                 else ""))
    if isinstance(node, ast.Subscript):
        base = _eval(node.value, names, text)
        key = _eval(node.slice, names, text)
        try:
            return base[key]
        except (KeyError, IndexError, TypeError):
            raise ExpressionError(f"'{text}': no item [{key!r}]") from None
    if isinstance(node, ast.BinOp) and type(node.op) in _BIN:
        return _BIN[type(node.op)](_eval(node.left, names, text), _eval(node.right, names, text))
    if isinstance(node, ast.UnaryOp):
        v = _eval(node.operand, names, text)
        if isinstance(node.op, ast.USub):
            return -v
        if isinstance(node.op, ast.UAdd):
            return +v
        if isinstance(node.op, ast.Not):
            return not v
    if isinstance(node, ast.BoolOp):
        vals = [_eval(v, names, text) for v in node.values]
        return all(vals) if isinstance(node.op, ast.And) else any(vals)
    if isinstance(node, ast.Compare) and len(node.ops) == 1 and type(node.ops[0]) in _CMP:
        return _CMP[type(node.ops[0])](_eval(node.left, names, text),
                                       _eval(node.comparators[0], names, text))
    if isinstance(node, ast.IfExp):
        return (_eval(node.body, names, text) if _eval(node.test, names, text)
                else _eval(node.orelse, names, text))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in _FUNCS:
        args = [_eval(a, names, text) for a in node.args]
        kwargs = {k.arg: _eval(k.value, names, text) for k in node.keywords}
        return _FUNCS[node.func.id](*args, **kwargs)
    raise ExpressionError(f"'{text}': '{ast.unparse(node)}' is not allowed in a check expression")
