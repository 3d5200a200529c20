"""Translate sympy expressions into CasADi SX graphs.

The translator walks the expression DAG, translating each distinct node
once, builds it with the CasADi operation of the same meaning, and then
eliminates common subexpressions (``casadi.cse``). It never prints code and evaluates it back (no
``lambdify`` strings), so what CasADi receives is exactly the sympy graph,
with shared subexpressions shared.

Supported nodes: numbers (Integer, Rational, Float and the constants
``pi``, ``E``), symbols, Add, Mul, Pow (integer powers by repeated
multiplication, ``1/2`` as sqrt), and the functions in :data:`FUNCTIONS`.
Anything else raises :class:`TranslationError` naming the node.
"""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

import casadi as ca
import sympy as sp

from ..errors import TranslationError

__all__ = ["TranslationError", "to_casadi", "matrix_to_casadi", "FUNCTIONS"]

#: sympy function class -> CasADi operation (one argument unless noted).
FUNCTIONS = {
    sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan,
    sp.asin: ca.asin, sp.acos: ca.acos, sp.atan: ca.atan,
    sp.sinh: ca.sinh, sp.cosh: ca.cosh, sp.tanh: ca.tanh,
    sp.exp: ca.exp, sp.log: ca.log, sp.Abs: ca.fabs, sp.sign: ca.sign,
    sp.atan2: ca.atan2, sp.Max: ca.fmax, sp.Min: ca.fmin,
}


def _int_power(base: ca.SX, k: int) -> ca.SX:
    """``base**k`` for a positive integer k by binary powering.

    Few multiplies, and exact for negative bases, unlike pow() through exp/log.
    """
    result = None
    sq = base
    while k:
        if k & 1:
            result = sq if result is None else result * sq
        k >>= 1
        if k:
            sq = sq * sq
    return result


class _Translator:
    """Memoised post-order walk.

    The memo is keyed by object identity, not by sympy equality: equal but
    distinct sympy objects share a hash, and comparing them is a deep walk,
    which made a dict keyed by expressions quadratic on large models.
    Structural sharing that identity misses is recovered afterwards by
    ``casadi.cse`` in C++.
    """

    def __init__(self, symbols: Mapping[sp.Symbol, ca.SX]):
        self.memo: dict[int, ca.SX] = {}
        self.keep: list[sp.Basic] = []  # keeps ids valid while the memo lives
        # Symbols are found by equality: sympy may hold several equal Symbol
        # objects, and comparing two symbols is cheap.
        self.symbols = dict(symbols)

    def put(self, e: sp.Basic, x: ca.SX) -> None:
        self.memo[id(e)] = x
        self.keep.append(e)

    def __call__(self, e: sp.Basic) -> ca.SX:
        memo = self.memo
        hit = memo.get(id(e))
        if hit is not None:
            return hit
        # Iterative post-order walk: deep trees would exceed Python's recursion limit.
        stack = [(e, False)]
        while stack:
            node, ready = stack.pop()
            if id(node) in memo:
                continue
            if not ready and node.args and not node.is_Number:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args if id(a) not in memo)
                continue
            self.put(node, self._node(node))
        return memo[id(e)]

    def _node(self, e: sp.Basic) -> ca.SX:
        memo = self.memo
        if e.is_Number:
            return ca.SX(int(e)) if e.is_Integer else ca.SX(float(e))
        if e is sp.pi or e is sp.E:
            return ca.SX(float(e))
        if e.is_Symbol:
            x = self.symbols.get(e)
            if x is None:
                raise TranslationError(f"free symbol {e} has no CasADi input")
            return x
        args = [memo[id(a)] for a in e.args]
        if e.is_Add:
            out = args[0]
            for a in args[1:]:
                out = out + a
            return out
        if e.is_Mul:
            out = args[0]
            for a in args[1:]:
                out = out * a
            return out
        if e.is_Pow:
            x = e.exp
            if x.is_Integer:
                k = int(x)
                if k == 0:
                    return ca.SX(1)
                r = _int_power(args[0], abs(k))
                return r if k > 0 else 1 / r
            if x == sp.Rational(1, 2):
                return ca.sqrt(args[0])
            if x == sp.Rational(-1, 2):
                return 1 / ca.sqrt(args[0])
            return args[0] ** args[1]
        f = FUNCTIONS.get(e.func)
        if f is not None:
            return f(*args)
        raise TranslationError(
            f"cannot translate sympy node {type(e).__name__} ({e!s:.80}) to CasADi; "
            f"supported: numbers, symbols, Add, Mul, Pow, {', '.join(k.__name__ for k in FUNCTIONS)}")


def to_casadi(exprs: Sequence[sp.Expr], symbols: Mapping[sp.Symbol, ca.SX],
              cse: bool = True, assignments: Sequence[tuple[sp.Symbol, sp.Expr]] = ()) -> list[ca.SX]:
    """Translate sympy expressions to CasADi SX scalars.

    Parameters
    ----------
    exprs : sequence of sympy expressions
        Translated together, so subexpressions shared between them are
        built once.
    symbols : mapping sympy.Symbol -> casadi.SX (scalar)
        The inputs; every free symbol of ``exprs`` must be a key.
    cse : bool
        Eliminate common subexpressions (default). The walk already
        translates every sympy object once (sharing by identity); then
        ``casadi.cse`` merges structurally equal subgraphs. Both keep the
        values exact; ``sympy.cse`` does the same job but takes tens of
        seconds on a 6-DOF arm with tilted axes.
    assignments : sequence of (sympy.Symbol, sympy.Expr)
        A straight-line program (:class:`mmgen.symbolic.program.Program`):
        each symbol is translated, in order, as its expression, which may use
        the inputs and the symbols assigned before it. Only assignments that
        the outputs need end up in the CasADi graph.

    Returns
    -------
    list of casadi.SX, one scalar per expression.
    """
    exprs = [sp.sympify(x) for x in exprs]
    tr = _Translator(symbols)
    for s, e in assignments:
        if s in tr.symbols:
            raise TranslationError(f"intermediate symbol {s} is assigned twice or shadows an input")
        tr.symbols[s] = tr(e)
    out = [tr(x) for x in exprs]
    if cse:
        out = ca.cse(out)
    return out


def matrix_to_casadi(mats: Iterable[sp.Matrix], symbols: Mapping[sp.Symbol, ca.SX],
                     cse: bool = True, assignments: Sequence[tuple[sp.Symbol, sp.Expr]] = ()) -> list[ca.SX]:
    """Translate several sympy matrices at once into CasADi SX matrices of the same shapes.

    Parameters
    ----------
    mats : iterable of sympy.Matrix
        Translated together (one :func:`to_casadi` call), so subexpressions shared between them are built once.
    symbols : mapping sympy.Symbol -> casadi.SX (scalar)
        The inputs; every free symbol of ``mats`` must be a key.
    cse : bool
        Eliminate common subexpressions with ``casadi.cse`` (default); see :func:`to_casadi`.
    assignments : sequence of (sympy.Symbol, sympy.Expr)
        Intermediate variables, translated in order first; see :func:`to_casadi`.

    Returns
    -------
    list of casadi.SX
        One matrix per input, of the same shape.

    Raises
    ------
    TranslationError
        On a sympy node that has no CasADi counterpart.
    """
    mats = [sp.Matrix(m) for m in mats]
    flat = [x for m in mats for x in m]  # row-major
    out = to_casadi(flat, symbols, cse, assignments)
    res, k = [], 0
    for m in mats:
        r, c = m.shape
        block = ca.SX(r, c)
        for i in range(r):
            for j in range(c):
                block[i, j] = out[k]
                k += 1
        res.append(block)
    return res
