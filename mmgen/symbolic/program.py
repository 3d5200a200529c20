"""Straight-line programs of sympy assignments: the form every derivation takes.

A recursive algorithm evaluated on symbols produces, per link, a handful
of small quantities (a rotation, a velocity, a force). Substituting them
into each other gives the flat expressions of the textbook, whose size
grows polynomially with the chain; keeping each of them as an assignment
to a fresh symbol keeps the program linear in the tree size, as in the
"customized symbolic" codes (Khalil & Kleinfinger's SYMORO, ROBOTRAN,
SymPyBotics). :class:`Program` records the assignments in order;
:meth:`Program.let` is the one way a quantity enters it.

Only what costs nothing is left inline: numbers (so that exact zeros from
axes and fixed frames vanish while deriving) and a symbol or its negation.

The helpers below work on plain lists of sympy scalars (3-vectors and
3 x 3 matrices as nested lists) rather than ``sympy.Matrix``, whose
construction checks cost more than the arithmetic on these sizes.
"""

from __future__ import annotations

from typing import Sequence

import sympy as sp

__all__ = ["Program", "ZERO", "ONE", "cross", "dot", "mv", "mtv", "mm", "skew_mul"]

ZERO = sp.Integer(0)
ONE = sp.Integer(1)


def _trivial(e: sp.Expr) -> bool:
    """Whether ``e`` costs nothing where it is used (so it needs no symbol of its own)."""
    if e.is_Number or e.is_Symbol:
        return True
    # -x: CasADi folds a negation into the operation that uses it.
    return e.is_Mul and len(e.args) == 2 and e.args[0] == -1 and e.args[1].is_Symbol


class Program:
    """An ordered list of assignments ``symbol = expression``.

    Each expression refers only to the program's inputs and to symbols
    assigned before it, so the list is a straight-line program that
    :func:`mmgen.functions.bridge.to_casadi` translates in order.

    Parameters
    ----------
    prefix : str
        Names of the intermediate symbols: ``<prefix><k>``. It must not be a
        prefix of any input symbol's name.
    """

    def __init__(self, prefix: str = "_v") -> None:
        self.prefix = prefix
        self.assignments: list[tuple[sp.Symbol, sp.Expr]] = []

    def let(self, e) -> sp.Expr:
        """``e`` itself when it is trivial, else a fresh symbol assigned to ``e``.

        Parameters
        ----------
        e : sympy expression or number

        Returns
        -------
        sympy expression
        """
        e = sp.sympify(e)
        if _trivial(e):
            return e
        s = sp.Symbol(f"{self.prefix}{len(self.assignments)}", real=True)
        self.assignments.append((s, e))
        return s

    def vec(self, v: Sequence) -> list:
        """:meth:`let` on every entry of a vector.

        Parameters
        ----------
        v : sequence of sympy expressions

        Returns
        -------
        list
        """
        return [self.let(x) for x in v]

    def mat(self, m: Sequence[Sequence]) -> list:
        """:meth:`let` on every entry of a nested-list matrix.

        Parameters
        ----------
        m : sequence of sequences of sympy expressions

        Returns
        -------
        list of lists
        """
        return [[self.let(x) for x in row] for row in m]

    def __len__(self) -> int:
        return len(self.assignments)

    def substitution(self) -> dict:
        """Intermediate symbol -> its expression over the inputs only (fully expanded).

        For small models and tests: the expanded expressions are as large as
        the flat derivation this class exists to avoid.
        """
        sub: dict = {}
        for s, e in self.assignments:
            sub[s] = e.xreplace(sub)
        return sub


def _mul(x, y):
    """``x * y``, without sympy's work when a factor is exactly 0 or 1 (what sympy returns, at no cost).

    Kinematic trees are full of exact zeros and ones (axes, fixed frames, the base at rest): about a
    third of the products of a floating-base derivation have a zero factor. For finite values: sympy's
    ``0 * oo`` is ``nan``, but a derivation never holds an infinity (the model's numbers are checked).
    """
    if x is ZERO or y is ZERO:
        return ZERO
    # A plain Python number keeps sympy's conversion (1 * 0.5 is a sympy Float).
    if x is ONE and isinstance(y, sp.Basic):
        return y
    if y is ONE and isinstance(x, sp.Basic):
        return x
    return x * y


def _sum(*terms):
    """``t0 + t1 + ...`` added left to right as Python would, skipping the sympy terms that are exactly 0."""
    if all(isinstance(t, sp.Basic) for t in terms):  # a plain number keeps Python's own sum
        terms = [t for t in terms if t is not ZERO] or [ZERO]
    acc = terms[0]
    for t in terms[1:]:
        acc = acc + t
    return acc


def _diff(x, y):
    """``x - y`` (sympy's own result when either is exactly 0)."""
    if y is ZERO and isinstance(x, sp.Basic):
        return x
    if x is ZERO and isinstance(y, sp.Basic):
        return -y
    return x - y


def cross(a, b) -> list:
    """A x b of 3-vectors.

    Parameters
    ----------
    a, b : sequence of 3 sympy expressions
    """
    return [_diff(_mul(a[1], b[2]), _mul(a[2], b[1])), _diff(_mul(a[2], b[0]), _mul(a[0], b[2])),
            _diff(_mul(a[0], b[1]), _mul(a[1], b[0]))]


def dot(a, b):
    """A . b of equal-length vectors.

    Parameters
    ----------
    a, b : sequence of sympy expressions
    """
    terms = [t for t in (_mul(x, y) for x, y in zip(a, b)) if t is not ZERO]
    return sp.Add(*terms) if len(terms) != 1 else sp.sympify(terms[0])


def mv(R, v) -> list:
    """R v for a 3 x 3 nested list R.

    Parameters
    ----------
    R : 3 x 3 nested list
    v : sequence of 3 sympy expressions
    """
    return [_sum(_mul(R[r][0], v[0]), _mul(R[r][1], v[1]), _mul(R[r][2], v[2])) for r in range(3)]


def mtv(R, v) -> list:
    """R^T v for a 3 x 3 nested list R.

    Parameters
    ----------
    R : 3 x 3 nested list
    v : sequence of 3 sympy expressions
    """
    return [_sum(_mul(R[0][c], v[0]), _mul(R[1][c], v[1]), _mul(R[2][c], v[2])) for c in range(3)]


def mm(A, B) -> list:
    """A B of 3 x 3 nested lists.

    Parameters
    ----------
    A, B : 3 x 3 nested lists
    """
    return [[_sum(_mul(A[r][0], B[0][c]), _mul(A[r][1], B[1][c]), _mul(A[r][2], B[2][c])) for c in range(3)]
            for r in range(3)]


def skew_mul(a, M) -> list:
    """[a]x M for a 3-vector a and a 3 x 3 nested list M (column by column cross products).

    Parameters
    ----------
    a : sequence of 3 sympy expressions
    M : 3 x 3 nested list
    """
    cols = [cross(a, [M[0][c], M[1][c], M[2][c]]) for c in range(3)]
    return [[cols[c][r] for c in range(3)] for r in range(3)]
