"""A generated force law as a program the compiled kernels run: the expression tree the derived cache
stores (:mod:`nanoptera.derive.exprdata`, a function of the strain ``r`` and the law's parameters),
its parameters bound to numbers, as postfix instructions over a stack of rows of cells.

Each instruction applies to a whole row of cells at once (one tight loop), so the compiled force costs
a few passes over the cells per node of the law, and no Python. The instructions are the tree's own
operations in its order: ``+ - * /`` fold left as the tree's nodes do, a power by a constant exponent
takes numpy's fast paths (``x**2`` as ``x*x``, ``x**0.5`` as ``sqrt``, ``x**-1`` as ``1/x``, as
``ndarray.__pow__`` does), and the elementary functions are numba's (libm's), which may differ from
numpy's vectorised ones in the last bit (``tests/test_compiled.py`` bounds it). A law outside these
operations has no program (:func:`law_program` says why) and runs in numpy.

Instructions are rows ``(opcode, operand)`` of an int64 array; ``operand`` indexes the constants (a
push) or counts a select's pairs.
"""
from __future__ import annotations

import operator
from dataclasses import dataclass

import numpy as np

# opcodes (the compiled kernels compare with these names): the stack's top rows are the operands,
# the result replaces them
PUSH_R, PUSH_CONST, ADD, SUB, MUL, DIV, POW, NEG, SELECT, POW_CONST = range(10)
SQRT, EXP, EXPM1, LOG, LOG1P, SIN, COS, TAN, SINH, COSH, TANH, ABS, ARCTAN = range(16, 29)
MAXIMUM, MINIMUM, LESS, LESS_EQUAL, GREATER, GREATER_EQUAL, EQUAL, NOT_EQUAL = range(48, 56)
UNARY = {f"numpy.{name}": SQRT + i for i, name in enumerate(
    ("sqrt", "exp", "expm1", "log", "log1p", "sin", "cos", "tan", "sinh", "cosh", "tanh", "abs", "arctan"))}
BINARY = {f"numpy.{name}": MAXIMUM + i for i, name in enumerate(
    ("maximum", "minimum", "less", "less_equal", "greater", "greater_equal", "equal", "not_equal"))}
CONSTANTS = {"numpy.pi": np.pi, "numpy.e": np.e}
_FOLDS = {"add": ADD, "sub": SUB, "mul": MUL, "div": DIV}
_PYTHON_FOLDS = {"add": operator.add, "sub": operator.sub, "mul": operator.mul, "div": operator.truediv}


class NoProgram(Exception):
    """The tree uses an operation the compiled kernels do not run (its message says which)."""


@dataclass(frozen=True, eq=False)
class LawProgram:
    """``code`` (n, 2) int64 instructions, ``constants`` float64, ``depth`` the stack rows it needs
    (compared and hashed as an object: its arrays are not hashable)."""

    code: np.ndarray
    constants: np.ndarray
    depth: int


def law_program(tree: dict, values: dict[str, float], mirror: float = 1.0) -> LawProgram:
    """The program of ``mirror * f(mirror * r, **values)`` for the tree of ``f(r, *params)``, as
    :class:`numerics.chains.Law` evaluates a mirrored law. Raises :class:`NoProgram` where the tree
    uses an operation outside the instruction set."""
    builder = _Builder(tree["params"][0], values, float(mirror))
    if mirror != 1.0:
        builder.constant(builder.mirror)
    builder.node(tree["body"])
    if mirror != 1.0:
        builder.emit(MUL, 0, -1)
    return LawProgram(np.array(builder.code, dtype=np.int64).reshape(-1, 2),
                      np.array(builder.constants, dtype=float), builder.deepest)


DOUBLE_DOUBLE_OPS = {PUSH_R, PUSH_CONST, ADD, SUB, MUL, DIV, NEG, POW_CONST, SQRT, EXP, EXPM1}  # numerics._double_double's
POWERS_MAX = 64  # the largest integer exponent the double-double power takes (binary powering)


def double_double_unsupported(program: LawProgram) -> str | None:
    """Why the double-double kernel cannot run ``program`` (None when it can): an instruction outside
    ``DOUBLE_DOUBLE_OPS``, or a constant exponent other than 1/2 or an integer up to ``POWERS_MAX``."""
    names = {code: name.removeprefix("numpy.") for name, code in (UNARY | BINARY).items()} | {
        POW: "power of the strain", SELECT: "piecewise definition"}
    for op, arg in program.code:
        if op not in DOUBLE_DOUBLE_OPS:
            return f"the force law's {names.get(int(op), int(op))} has no double-double instruction"
        e = program.constants[arg] if op == POW_CONST else 0.0
        if e != 0.5 and (e != round(e) or abs(e) > POWERS_MAX):
            return f"the force law's power {e:g} has no double-double instruction (1/2 or an integer up to {POWERS_MAX})"
    return None


class _Builder:
    """Postfix code of a tree, the stack depth tracked as it is emitted."""

    def __init__(self, strain: str, values: dict[str, float], mirror: float) -> None:
        self.strain, self.values, self.mirror = strain, values, mirror
        self.code: list[tuple[int, int]] = []
        self.constants: list[float] = []
        self.height = self.deepest = 0

    def emit(self, op: int, operand: int, change: int) -> None:
        self.code.append((op, operand))
        self.height += change
        self.deepest = max(self.deepest, self.height)

    def constant(self, value: float) -> None:
        self.constants.append(float(value))
        self.emit(PUSH_CONST, len(self.constants) - 1, 1)

    def node(self, node: list) -> None:
        kind, body = node[0], node[1:]
        value = _constant(node, self.values)
        if value is not None:
            self.constant(value)
        elif kind == "sym" and body[0] != self.strain:
            raise NoProgram(f"the law's parameter {body[0]} is given no value")
        elif kind == "sym":  # the strain (the parameters are constants above)
            if self.mirror != 1.0:
                self.constant(self.mirror)
            self.emit(PUSH_R, 0, 1)
            if self.mirror != 1.0:
                self.emit(MUL, 0, -1)
        elif kind in _FOLDS:
            self.node(body[0])
            for operand in body[1:]:
                self.node(operand)
                self.emit(_FOLDS[kind], 0, -1)
        elif kind == "pow" and _constant(body[1], self.values) is not None:  # numpy's scalar exponent
            self.node(body[0])
            self.constants.append(_constant(body[1], self.values))
            self.emit(POW_CONST, len(self.constants) - 1, 0)
        elif kind == "pow":
            self.node(body[0])
            self.node(body[1])
            self.emit(POW, 0, -1)
        elif kind == "neg":
            self.node(body[0])
            self.emit(NEG, 0, 0)
        elif kind == "fn" and body[0] in UNARY and len(body) == 2:
            self.node(body[1])
            self.emit(UNARY[body[0]], 0, 0)
        elif kind == "fn" and body[0] in BINARY and len(body) == 3:
            self.node(body[1])
            self.node(body[2])
            self.emit(BINARY[body[0]], 0, -1)
        elif kind == "select":
            (_, *conditions), (_, *choices) = body
            for c, v in zip(conditions, choices):
                self.node(c)
                self.node(v)
            self.emit(SELECT, len(conditions), 1 - 2 * len(conditions))
        else:
            raise NoProgram(f"the law's {kind} node {str(node)[:40]} has no compiled instruction")


def _constant(node: list, values: dict[str, float]) -> float | None:
    """A node's value where it depends on no strain: a literal, a bound parameter, a constant, or
    arithmetic of those as Python evaluates it (what the rebuilt numpy function computes too)."""
    kind, body = node[0], node[1:]
    if kind == "sym":
        return values[body[0]] if body[0] in values else None
    if kind in ("int", "float", "bool"):
        return float(float.fromhex(body[0]) if kind == "float" else body[0])
    if kind == "const" and body[0] in CONSTANTS:
        return CONSTANTS[body[0]]
    if kind in _FOLDS or kind in ("pow", "neg"):
        parts = [_exact(n) for n in body]
        value = _python(kind, parts) if all(p is not None for p in parts) else None
        return float(value) if isinstance(value, (int, float)) else None
    return None


def _exact(node: list) -> int | float | None:
    """A literal's Python value (an int stays an int, as in the tree's folding), else None."""
    kind, body = node[0], node[1:]
    if kind == "int":
        return body[0]
    if kind == "float":
        return float.fromhex(body[0])
    if kind in _FOLDS or kind in ("pow", "neg"):
        parts = [_exact(n) for n in body]
        value = _python(kind, parts) if all(p is not None for p in parts) else None
        return value if isinstance(value, (int, float)) else None  # a complex one is no law's
    return None


def _python(kind: str, parts: list) -> int | float | complex | None:
    """Python's arithmetic of literals, as the rebuilt function folds it; None where it raises
    (``1/0``: left to the instructions, which give numpy's inf or NaN)."""
    try:
        return _folded(kind, parts)
    except (ArithmeticError, OverflowError):
        return None


def _folded(kind: str, parts: list) -> int | float | complex:
    if kind == "neg":
        return -parts[0]
    if kind == "pow":
        return parts[0] ** parts[1]
    out = parts[0]
    for p in parts[1:]:
        out = _PYTHON_FOLDS[kind](out, p)
    return out
