"""Signal arithmetic: ``reference.q1_ref - plant.q1``, ``hypot(plant.x - reference.x_ref, ...)``.

An :class:`Expression` is parsed once from text (Python's expression grammar, read by
:mod:`ast` with a whitelist; nothing is ever evaluated by Python itself) and evaluated
on recorded signals, either as numpy arrays (:meth:`Expression.evaluate`) or as CasADi
expressions for gradients (:meth:`Expression.symbolic`). The grammar:

* a signal ``unit.variable`` (both identifiers), or an element of an array variable
  ``unit.variable[i,j]`` (integer indices from 1, as FMI 3.0 arrays are recorded), a number,
  ``t`` (time in s);
* ``+ - * /``, ``**`` (also written ``^``), unary ``-``, parentheses;
* functions ``abs sqrt exp log sin cos tan tanh hypot min max sign``.

Units follow the signals' units where that is simple: a sum or difference of signals
with the same unit keeps it, ``abs`` and unary minus keep it, a product joins units with
``.``, a quotient with ``/``, a power writes ``^k``; anything else is "" (give the
metric's unit explicitly then).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from cosim.errors import CosimError

__all__ = ["Expression", "ExpressionError", "parse_expression", "signal_expression", "FUNCTIONS"]

FUNCTIONS = ("abs", "sqrt", "exp", "log", "sin", "cos", "tan", "tanh", "hypot", "min", "max", "sign")
_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}


class ExpressionError(CosimError, ValueError):
    """An expression that cannot be read or evaluated (says which part and why)."""


def _signal(node: ast.AST) -> str | None:
    """The signal name ``node`` stands for (``unit.variable`` or ``unit.variable[i,j]``),
    or None when it is not a signal."""
    if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
        return f"{node.value.id}.{node.attr}"
    if isinstance(node, ast.Subscript):
        base = _signal(node.value) if isinstance(node.value, ast.Attribute) else None
        elts = node.slice.elts if isinstance(node.slice, ast.Tuple) else [node.slice]
        if base and all(isinstance(e, ast.Constant) and type(e.value) is int and e.value >= 1
                        for e in elts):
            return f"{base}[{','.join(str(e.value) for e in elts)}]"
    return None


def _signals_in(node: ast.AST, out: list[str]) -> None:
    name = _signal(node)
    if name is not None:
        if name not in out:
            out.append(name)
        return
    for child in ast.iter_child_nodes(node):
        _signals_in(child, out)


def _numpy_ops() -> dict[str, Callable]:
    return {"abs": np.abs, "sqrt": np.sqrt, "exp": np.exp, "log": np.log, "sin": np.sin,
            "cos": np.cos, "tan": np.tan, "tanh": np.tanh, "hypot": np.hypot,
            "min": np.minimum, "max": np.maximum, "sign": np.sign}


def _casadi_ops() -> dict[str, Callable]:
    import casadi as ca

    return {"abs": ca.fabs, "sqrt": ca.sqrt, "exp": ca.exp, "log": ca.log, "sin": ca.sin,
            "cos": ca.cos, "tan": ca.tan, "tanh": ca.tanh,
            "hypot": lambda a, b: ca.sqrt(a * a + b * b), "min": ca.fmin, "max": ca.fmax,
            "sign": ca.sign}


@dataclass(frozen=True)
class Expression:
    """A parsed signal expression (see the module docstring)."""

    text: str
    tree: ast.expr

    @property
    def signals(self) -> tuple[str, ...]:
        """The ``unit.variable`` names it reads, in order of first appearance."""
        out: list[str] = []
        _signals_in(self.tree, out)  # checked by parse_expression
        return tuple(out)

    @property
    def is_signal(self) -> bool:
        """Whether it is one signal and nothing else."""
        return _signal(self.tree) is not None

    def evaluate(self, signals: Mapping[str, np.ndarray], time: np.ndarray | None = None) -> np.ndarray:
        """The value at every sample: ``signals`` maps each name to its samples."""
        with np.errstate(all="ignore"):  # an infinity or NaN is a value like any other here
            return np.asarray(self._eval(self.tree, signals, time, _numpy_ops()), dtype=float)

    def symbolic(self, signals: Mapping, time=None):
        """The same as a CasADi expression of the (symbolic) ``signals`` rows."""
        return self._eval(self.tree, signals, time, _casadi_ops())

    def unit(self, units: Mapping[str, str]) -> str:
        """Its unit from the signals' ``units`` (see the module docstring)."""
        return _unit(self.tree, units)

    def _eval(self, node, signals, time, ops):
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):  # only "t" passes the parser
            if time is None:
                raise ExpressionError(f"{self.text!r}: no time axis to evaluate 't' on")
            return time
        name = _signal(node)
        if name is not None:
            try:
                return signals[name]
            except KeyError:
                raise ExpressionError(f"{self.text!r}: signal {name} is not recorded") from None
        if isinstance(node, ast.UnaryOp):
            v = self._eval(node.operand, signals, time, ops)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp):
            a = self._eval(node.left, signals, time, ops)
            b = self._eval(node.right, signals, time, ops)
            op = _BINARY[type(node.op)]
            if op == "+":
                return a + b
            if op == "-":
                return a - b
            if op == "*":
                return a * b
            if op == "/":
                return a / b
            return a ** b
        if isinstance(node, ast.Call):
            args = [self._eval(a, signals, time, ops) for a in node.args]
            return ops[node.func.id](*args)
        raise ExpressionError(f"{self.text!r}: cannot evaluate {ast.dump(node)}")  # not parsed


_ARITY = {"hypot": 2, "min": 2, "max": 2}


def _check(node: ast.AST, text: str) -> None:
    def bad(why: str):
        raise ExpressionError(f"{text!r}: {why}")

    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            bad(f"{node.value!r} is not a number")
    elif isinstance(node, ast.Name):
        if node.id != "t":
            bad(f"{node.id!r} is not a signal (write unit.variable) or 't'")
    elif isinstance(node, ast.Attribute):
        if not isinstance(node.value, ast.Name):
            bad("a signal is unit.variable, with one dot")
    elif isinstance(node, ast.Subscript):
        if _signal(node) is None:
            bad("an array element is unit.variable[i,j], with integer indices from 1")
    elif isinstance(node, ast.UnaryOp):
        if not isinstance(node.op, (ast.USub, ast.UAdd)):
            bad("only unary + and - are allowed")
        _check(node.operand, text)
    elif isinstance(node, ast.BinOp):
        if type(node.op) not in _BINARY:
            bad(f"operator {type(node.op).__name__} is not allowed (use + - * / **)")
        _check(node.left, text)
        _check(node.right, text)
    elif isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            bad(f"unknown function; functions are {', '.join(FUNCTIONS)}")
        if node.keywords:
            bad("functions take positional arguments only")
        n = _ARITY.get(node.func.id, 1)
        if len(node.args) != n:
            bad(f"{node.func.id}() takes {n} argument{'s' if n > 1 else ''}, got {len(node.args)}")
        for a in node.args:
            _check(a, text)
    else:
        bad(f"{type(node).__name__} is not allowed in a signal expression")


def parse_expression(text: str) -> Expression:
    """The :class:`Expression` of ``text``; raises :class:`ExpressionError` saying what
    is wrong (one line)."""
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError(f"{text!r}: an expression must be non-empty text")
    if len(text) > 2000:
        raise ExpressionError(f"expression of {len(text)} characters: at most 2000")
    source = text.strip().replace("^", "**")
    try:
        tree = ast.parse(source, mode="eval").body
    except SyntaxError as exc:
        raise ExpressionError(f"{text!r}: not a valid expression ({exc.msg})") from None
    except (ValueError, RecursionError, MemoryError):
        raise ExpressionError(f"{text!r}: not a valid expression") from None
    try:
        _check(tree, text)
    except RecursionError:
        raise ExpressionError(f"{text!r}: nested too deeply") from None
    return Expression(text.strip(), tree)


def signal_expression(name: str) -> Expression:
    """The expression of the one recorded signal ``unit.variable``, whatever characters
    the variable's name holds (an FMU's ``der(x)`` or ``a.b[1]``, which the grammar does
    not read as a signal)."""
    unit, _, variable = name.partition(".")
    return Expression(name, ast.Attribute(value=ast.Name(id=unit, ctx=ast.Load()), attr=variable,
                                          ctx=ast.Load()))


def _unit(node, units: Mapping[str, str]) -> str:
    name = _signal(node)
    if name is not None:
        return units.get(name, "")
    if isinstance(node, ast.Name):
        return "s"
    if isinstance(node, ast.UnaryOp):
        return _unit(node.operand, units)
    if isinstance(node, ast.Call):
        if node.func.id in ("abs", "min", "max", "hypot"):
            us = {_unit(a, units) for a in node.args}
            return us.pop() if len(us) == 1 else ""
        return ""
    if isinstance(node, ast.BinOp):
        a, b = _unit(node.left, units), _unit(node.right, units)
        op = _BINARY[type(node.op)]
        if isinstance(node.left, ast.Constant) and op in "*/":
            return b if op == "*" else (f"1/{b}" if b else "")
        if isinstance(node.right, ast.Constant):
            if op in "*/":
                return a
            if op == "**" and a:
                k = node.right.value
                return f"{a}^{int(k) if float(k).is_integer() else k}"
        if op in "+-":
            return a if a == b else ""
        if op == "*" and a and b:
            return f"{a}.{b}"
        if op == "/" and a and b:
            return "" if a == b else f"{a}/{b}"
    return ""
