"""Generated functions as data: the expression a lambdified function evaluates, as a tree of JSON nodes
over a fixed set of operations, and the interpreter that turns such a tree back into a function.

:func:`tree` reads the body lambdify printed with :mod:`ast` (it is parsed, never run) and keeps it only
if every node is of a kind in :data:`KINDS` and every global name it uses is one of :data:`NAMES`.
:func:`rebuild` checks a tree against the same tables and composes one closure per node, once; a call
runs those closures on its arguments. Each node is the Python operation lambdify's printer wrote (``+``,
``*``, ``**``, a numpy ufunc, an mpmath function, ...), applied to the same objects in the same order,
so a rebuilt function returns what the lambdified one returns, bit for bit, broadcasting over numpy
arrays as it does, and mpmath functions compute at the caller's working precision (at load only
arithmetic of Python numbers is evaluated, as CPython's compiler folds it in lambdify's code). It can
do nothing else: no other name can be reached and nothing is compiled.

Nodes (``...`` one or more operands; ``add``, ``sub``, ``mul``, ``div`` fold left: ``((a - b) - c)``):

* ``["sym", name]`` a parameter; ``["int", n]``, ``["float", hex]``, ``["complex", re_hex, im_hex]``;
* ``["const", "numpy.pi"]`` and ``["fn", "numpy.tanh", x, ...]``: an entry of :data:`NAMES`;
* ``["add", a, b, ...]``, ``["sub", ...]``, ``["mul", ...]``, ``["div", ...]``, ``["pow", a, b]``,
  ``["neg", a]``;
* ``["tuple", ...]``, ``["list", ...]``: several outputs (and mpmath's exact float literals,
  ``mpf((sign, man, exp, bc))``);
* a piecewise expression (a law with a contact that opens, its derivative and potential):
  ``["bool", b]``, ``["select", ["list", condition, ...], ["list", value, ...]]``
  (``numpy.select(conditions, values, default=nan)``) over the comparison ufuncs of :data:`NAMES`;
  lambdify's ``reduce(maximum, [a, b, c])`` is the node ``maximum(maximum(a, b), c)``.

A tree is ``{"params": [name, ...], "body": node}``.
"""
from __future__ import annotations

import ast
import builtins
import functools
import inspect
import math
import operator
import textwrap
import types
from typing import Any, Callable

import mpmath
import numpy as np

Closure = Callable[[tuple], Any]  # a node compiled to a function of the call's arguments

_ELEMENTARY = ("sqrt", "exp", "expm1", "log", "log1p", "sin", "cos", "tan", "sinh", "cosh", "tanh")
# name -> (object, number of arguments; None for a constant): everything a tree can reach
NAMES: dict[str, tuple[Any, int | None]] = {
    **{f"numpy.{f}": (getattr(np, f), 1) for f in (*_ELEMENTARY, "arcsin", "arccos", "arctan", "real", "imag",
                                                   "conjugate", "angle", "abs")},
    "numpy.arctan2": (np.arctan2, 2), "numpy.pi": (np.pi, None), "numpy.e": (np.e, None),
    **{f"mpmath.{f}": (getattr(mpmath, f), 1) for f in (*_ELEMENTARY, "asin", "acos", "atan", "re", "im", "conj",
                                                        "arg", "gamma", "mpf")},
    "mpmath.atan2": (mpmath.atan2, 2), "mpmath.pi": (mpmath.pi, None), "mpmath.e": (mpmath.e, None),
    "math.gamma": (math.gamma, 1), "builtins.abs": (builtins.abs, 1),
    **{f"numpy.{f}": (getattr(np, f), 2) for f in ("maximum", "minimum", "less", "less_equal", "greater",
                                                   "greater_equal", "equal", "not_equal")},
}
_REDUCIBLE = ("numpy.maximum", "numpy.minimum")  # lambdify prints Max and Min as reduce(maximum, [...])
_BY_ID = {id(obj): name for name, (obj, _) in NAMES.items()}
_FOLDS = {"add": operator.add, "sub": operator.sub, "mul": operator.mul, "div": operator.truediv}
_AST_OPS = {ast.Add: "add", ast.Sub: "sub", ast.Mult: "mul", ast.Div: "div", ast.Pow: "pow"}
KINDS = ("sym", "int", "float", "complex", "bool", "const", "fn", *_FOLDS, "pow", "neg", "tuple", "list", "select")
INT_BITS = 4096  # an integer literal's bound (an mpmath literal's mantissa has the precision's bits)


class GeneratedFunction:
    """A function rebuilt from a tree: called with its parameters positionally or by name, like the
    lambdified one.

    ``params`` are the parameter names and ``tree`` the data it was rebuilt from (what the cache stores).
    """

    __slots__ = ("params", "tree", "_body")

    def __init__(self, params: tuple[str, ...], tree: dict, body: Closure) -> None:
        self.params, self.tree, self._body = params, tree, body

    def __call__(self, *args: Any, **named: Any) -> Any:
        if named:
            args = self._arguments(args, named)
        if len(args) != len(self.params):
            raise TypeError(f"generated function ({', '.join(self.params)}) takes {len(self.params)} arguments, "
                            f"{len(args)} given")
        return self._body(args)

    def _arguments(self, args: tuple, named: dict[str, Any]) -> tuple:
        """The positional arguments ``args`` followed by the rest of the parameters, by name."""
        rest = self.params[len(args):]
        unknown = set(named) - set(rest)
        if unknown or len(named) != len(rest):
            raise TypeError(f"generated function ({', '.join(self.params)}) called with {', '.join(named)} by name "
                            f"after {len(args)} positional arguments")
        return args + tuple(named[name] for name in rest)

    def __repr__(self) -> str:
        return f"<generated function ({', '.join(self.params)})>"


# ---------------------------------------------------------------- lambdified function -> tree


def tree(fn: Callable) -> dict:
    """The tree of a function lambdify generated (or of one :func:`rebuild` made).

    Raises
    ------
    TypeError
        If ``fn`` is not a single ``return`` of an expression made of :data:`KINDS` over its
        positional parameters and :data:`NAMES` (e.g. a closure, or a function outside the table).
    """
    if isinstance(fn, GeneratedFunction):
        return fn.tree
    if not isinstance(fn, types.FunctionType) or fn.__closure__ or fn.__defaults__ or fn.__kwdefaults__:
        raise TypeError(f"{fn!r} is not a generated function: it carries state besides its expression")
    (node,) = ast.parse(textwrap.dedent(inspect.getsource(fn))).body
    if not (isinstance(node, ast.FunctionDef) and _plain(node.args) and len(node.body) == 1
            and isinstance(node.body[0], ast.Return) and node.body[0].value is not None):
        raise TypeError(f"{fn.__qualname__} is not one expression of positional parameters")
    params = [a.arg for a in node.args.args]
    return {"params": params, "body": _from_ast(node.body[0].value, set(params), fn.__globals__)}


def _plain(args: ast.arguments) -> bool:
    return not (args.posonlyargs or args.vararg or args.kwonlyargs or args.kwarg or args.defaults)


def _from_ast(node: ast.expr, params: set[str], env: dict) -> list:
    """The tree node of one printed expression node (``env``: the generated function's globals)."""
    sub = lambda n: _from_ast(n, params, env)
    if isinstance(node, ast.Name) and node.id in params:
        return ["sym", node.id]
    if isinstance(node, ast.Name):
        return ["const", _name(node.id, env, None)]
    if isinstance(node, ast.Constant) and type(node.value) in (int, float, complex):
        return _number(node.value)
    if isinstance(node, ast.Constant) and type(node.value) is bool:
        return ["bool", node.value]
    if isinstance(node, ast.BinOp) and type(node.op) in _AST_OPS:
        kind, left = _AST_OPS[type(node.op)], sub(node.left)
        flat = kind in _FOLDS and isinstance(node.left, ast.BinOp) and left[0] == kind
        return [*left, sub(node.right)] if flat else [kind, left, sub(node.right)]
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        return ["neg", sub(node.operand)]
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and _bound(node.func.id, env) is functools.reduce:
        return _reduced(node, sub, env)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and _bound(node.func.id, env) is np.select:
        return _selected(node, sub, env)
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        return ["fn", _name(node.func.id, env, len(node.args)), *map(sub, node.args)]
    if isinstance(node, (ast.Tuple, ast.List)):
        return ["tuple" if isinstance(node, ast.Tuple) else "list", *map(sub, node.elts)]
    raise TypeError(f"generated code {ast.unparse(node)!r} is not made of the cache's node kinds")


def _bound(name: str, env: dict) -> Any:
    """What a global name of generated code is bound to."""
    return env[name] if name in env else getattr(builtins, name, None)


def _reduced(node: ast.Call, sub: Callable[[ast.expr], list], env: dict) -> list:
    """``reduce(f, [a, b, c])`` (lambdify's Max and Min) as ``f(f(a, b), c)``."""
    if node.keywords or len(node.args) != 2 or not isinstance(node.args[0], ast.Name) \
            or not isinstance(node.args[1], (ast.List, ast.Tuple)) or len(node.args[1].elts) < 2:
        raise TypeError(f"generated code {ast.unparse(node)!r} is not a reduce of a list by a function of two")
    name = _name(node.args[0].id, env, 2)
    if name not in _REDUCIBLE:
        raise TypeError(f"generated code reduces by {name}, which is not one of {', '.join(_REDUCIBLE)}")
    first, *rest = map(sub, node.args[1].elts)
    return functools.reduce(lambda acc, x: ["fn", name, acc, x], rest, first)


def _selected(node: ast.Call, sub: Callable[[ast.expr], list], env: dict) -> list:
    """``select([c, ...], [v, ...], default=nan)`` (lambdify's Piecewise) as a ``select`` node."""
    keywords = {k.arg: k.value for k in node.keywords}
    default = keywords.get("default")
    if not (len(node.args) == 2 and set(keywords) == {"default"} and isinstance(default, ast.Name)
            and _bound(default.id, env) is not None and np.isnan(_bound(default.id, env))
            and all(isinstance(a, ast.List) for a in node.args) and len(node.args[0].elts) == len(node.args[1].elts)):
        raise TypeError(f"generated code {ast.unparse(node)!r} is not select(conditions, values, default=nan)")
    return ["select", *map(sub, node.args)]


def _name(name: str, env: dict, arity: int | None) -> str:
    """The :data:`NAMES` entry a global name of generated code is bound to, with that arity."""
    obj = _bound(name, env)
    qualname = _BY_ID.get(id(obj))
    if qualname is None or NAMES[qualname][1] != arity:
        raise TypeError(f"generated code uses {name} = {obj!r}, which is not in the cache's table of names"
                        f" as {'a constant' if arity is None else f'a function of {arity} arguments'}")
    return qualname


def _number(value: int | float | complex) -> list:
    if isinstance(value, int):
        return ["int", value]
    if isinstance(value, float):
        return ["float", value.hex()]
    return ["complex", value.real.hex(), value.imag.hex()]


# ---------------------------------------------------------------- tree -> function


def rebuild(data: Any) -> GeneratedFunction:
    """The function a tree describes, its closures built once.

    Raises
    ------
    ValueError
        If ``data`` is not a tree: not ``{"params", "body"}``, parameters that are not distinct names,
        a node of an unknown kind or arity, a name outside :data:`NAMES`, a malformed literal.
    """
    if not (isinstance(data, dict) and set(data) == {"params", "body"} and isinstance(data["params"], list)):
        raise ValueError("a generated function is not {params, body}")
    params = data["params"]
    if not all(isinstance(p, str) and p.isidentifier() for p in params) or len(set(params)) != len(params):
        raise ValueError(f"parameters {params!r} are not distinct names")
    return GeneratedFunction(tuple(params), data, _closure(data["body"], {p: i for i, p in enumerate(params)}))


def _closure(node: Any, index: dict[str, int]) -> Closure:
    """One node's closure (``index``: each parameter's position among the call's arguments)."""
    if not (isinstance(node, list) and node and node[0] in KINDS):
        raise ValueError(f"{_short(node)} is not a node of a known kind")
    kind, body = node[0], node[1:]
    if kind in ("sym", "int", "float", "complex", "bool", "const"):
        return _leaf(kind, body, index)
    if kind == "fn":
        return _call(body, index)
    if kind == "select":
        return _select(body, index)
    parts = [_closure(n, index) for n in body]
    if kind in _FOLDS:
        return _folded(_fold(_FOLDS[kind], parts, node), parts)
    if kind == "pow" and len(parts) == 2:
        base, exponent = parts
        return lambda a: base(a) ** exponent(a)
    if kind == "neg" and len(parts) == 1:
        (operand,) = parts
        return _folded(lambda a: -operand(a), parts)
    if kind == "tuple":
        return lambda a: tuple(p(a) for p in parts)
    if kind == "list":
        return lambda a: [p(a) for p in parts]
    raise ValueError(f"{_short(node)}: wrong number of operands")


def _leaf(kind: str, body: list, index: dict[str, int]) -> Closure:
    """A parameter, a literal or a constant of :data:`NAMES`."""
    if kind == "sym" and len(body) == 1 and isinstance(body[0], str) and body[0] in index:
        return operator.itemgetter(index[body[0]])
    if kind == "const" and len(body) == 1 and isinstance(body[0], str) and NAMES.get(body[0], (0, 0))[1] is None:
        value = NAMES[body[0]][0]
    elif kind == "bool" and len(body) == 1 and type(body[0]) is bool:
        value = body[0]
    elif kind == "int" and len(body) == 1 and type(body[0]) is int and body[0].bit_length() <= INT_BITS:
        value = body[0]
    elif kind == "float" and len(body) == 1 and isinstance(body[0], str):
        value = _from_hex(body[0])
    elif kind == "complex" and len(body) == 2 and all(isinstance(b, str) for b in body):
        value = complex(_from_hex(body[0]), _from_hex(body[1]))
    else:
        raise ValueError(f"{_short([kind, *body])} is not a {kind} node")
    return _Constant(value)


def _from_hex(text: str) -> float:
    try:
        return float.fromhex(text)
    except OverflowError as exc:
        raise ValueError(f"{text!r} is not a float") from exc


def _call(body: list, index: dict[str, int]) -> Closure:
    """``["fn", name, x, ...]``: a function of :data:`NAMES` of as many arguments."""
    name, args = (body[0], body[1:]) if body else (None, [])
    fn, arity = NAMES.get(name, (None, None)) if isinstance(name, str) else (None, None)
    if arity != len(args):
        raise ValueError(f"{_short(['fn', *body])}: not a function of {len(args)} arguments in the table")
    parts = [_closure(n, index) for n in args]
    if arity == 1:
        (x,) = parts
        return lambda a: fn(x(a))
    return lambda a: fn(*[p(a) for p in parts])


def _select(body: list, index: dict[str, int]) -> Closure:
    """``["select", ["list", c, ...], ["list", v, ...]]``: ``numpy.select`` with lambdify's default nan."""
    if not (len(body) == 2 and all(isinstance(b, list) and b[:1] == ["list"] for b in body)
            and len(body[0]) == len(body[1]) > 1):
        raise ValueError(f"{_short(['select', *body])}: not a select of as many conditions as values")
    conditions, values = (_closure(b, index) for b in body)

    def select(a: tuple) -> Any:
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):  # every branch is evaluated,
            choices = values(a)  # past its own piece too (a negative base's power there): not warned of
        return np.select(conditions(a), choices, default=np.nan)

    return select


class _Constant:
    """A node of a fixed value (a literal, a constant of :data:`NAMES`, or arithmetic of Python numbers)."""

    __slots__ = ("value",)

    def __init__(self, value: Any) -> None:
        self.value = value

    def __call__(self, a: tuple) -> Any:
        return self.value


def _folded(closure: Closure, parts: list[Closure]) -> Closure:
    """``closure``, evaluated now if its operands are Python numbers: what CPython's compiler folds in
    lambdify's code, and the same value as at a call (mpmath numbers, which depend on the caller's
    precision, and errors such as ``1/0`` are left to the call)."""
    if not all(isinstance(p, _Constant) and type(p.value) in (int, float, complex) for p in parts):
        return closure
    try:
        return _Constant(closure(()))
    except ArithmeticError:
        return closure


def _fold(op: Callable[[Any, Any], Any], parts: list[Closure], node: list) -> Closure:
    """``((p0 op p1) op p2) ...``, as Python evaluates ``p0 op p1 op p2``."""
    if len(parts) < 2:
        raise ValueError(f"{_short(node)}: fewer than two operands")
    if len(parts) == 2:
        left, right = parts
        return lambda a: op(left(a), right(a))
    first, rest = parts[0], parts[1:]

    def fold(a: tuple) -> Any:
        acc = first(a)
        for p in rest:
            acc = op(acc, p(a))
        return acc

    return fold


def _short(node: Any) -> str:
    """A node's start, for a one-line message."""
    text = repr(node)
    return text if len(text) <= 60 else text[:57] + "..."
