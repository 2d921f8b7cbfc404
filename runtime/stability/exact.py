"""Evaluate a CasADi SX Function's algorithm on any number type (exact rationals, intervals).

The checker needs the coefficients of the symbolic Lyapunov derivative *exactly*: a cancellation
such as β1/2·β1 − β1²/2 must come out 0, not ±1 ulp. Floats from the user are exact rationals,
so walking CasADi's instruction list with :class:`fractions.Fraction` operands reproduces the
expression's value exactly. Only the rational operations are allowed; anything else (pow, exp,
…) raises, so an irrational step can never be mistaken for an exact one.
"""

from __future__ import annotations

from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import casadi as ca

_BINARY = {
    ca.OP_ADD: lambda a, b: a + b,
    ca.OP_SUB: lambda a, b: a - b,
    ca.OP_MUL: lambda a, b: a * b,
    ca.OP_DIV: lambda a, b: a / b,
}
_UNARY = {
    ca.OP_NEG: lambda a: -a,
    ca.OP_SQ: lambda a: a * a,
    ca.OP_TWICE: lambda a: a + a,
    ca.OP_ASSIGN: lambda a: a,
    ca.OP_INV: lambda a: 1 / a,
    ca.OP_FABS: lambda a: abs(a),
}


class NotRational(ValueError):
    """The Function uses an operation that has no exact rational evaluation."""


def evaluate(f: ca.Function, inputs: Sequence[Sequence[Any]]) -> list[list[Any]]:
    """Outputs of ``f`` (dense) evaluated on ``inputs`` (per input, its nonzeros) with their type.

    Constants of the expression are converted to :class:`Fraction` exactly.
    """
    if not f.is_a("SXFunction"):
        raise TypeError(f"{f.name()} is not an SXFunction")
    work: dict[int, Any] = {}
    outs = [[Fraction(0)] * f.nnz_out(i) for i in range(f.n_out())]
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        ins, res = f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_CONST:
            work[res[0]] = Fraction(f.instruction_constant(k))
        elif op == ca.OP_INPUT:
            work[res[0]] = inputs[ins[0]][ins[1]]
        elif op == ca.OP_OUTPUT:
            outs[res[0]][res[1]] = work[ins[0]]
        elif op in _BINARY:
            work[res[0]] = _BINARY[op](work[ins[0]], work[ins[1]])
        elif op in _UNARY:
            work[res[0]] = _UNARY[op](work[ins[0]])
        else:
            raise NotRational(f"{f.name()}: operation {op} has no exact rational evaluation")
    return outs
