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
    tr = _BatchedTranslator(symbols)
    for s, e in assignments:
        if s in tr.symbols:
            raise TranslationError(f"intermediate symbol {s} is assigned twice or shadows an input")
        tr.symbols[s] = tr(e)
    out = tr.make([tr(x) for x in exprs])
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


#: Elementwise CasADi operations of the batched translation, by kind (unary ones take one argument).
_BINARY = {"add": lambda a, b: a + b, "mul": lambda a, b: a * b, "div": lambda a, b: a / b,
           "pow": lambda a, b: a ** b, "atan2": ca.atan2, "fmax": ca.fmax, "fmin": ca.fmin}
_UNARY = {"sqrt": ca.sqrt, **{f.__name__: g for f, g in FUNCTIONS.items() if g not in (ca.atan2, ca.fmax, ca.fmin)}}
_BINARY_FUNCS = {sp.atan2: "atan2", sp.Max: "fmax", sp.Min: "fmin"}


class _BatchedTranslator:
    """Memoised post-order walk of sympy expressions into CasADi, the operations made in vectors.

    The memo is keyed by object identity, not by sympy equality: equal but
    distinct sympy objects share a hash, and comparing them is a deep walk,
    which made a dict keyed by expressions quadratic on large models.
    Structural sharing that identity misses is recovered afterwards by
    ``casadi.cse``.

    A CasADi operation on two 1 x 1 SX costs about 38 us from Python (SWIG's dispatch), the same
    operation on vectors about 0.34 us per element plus 1.4 us to split the result: so every sympy
    node is first decomposed into the binary operations the scalar walk would make (the same left
    folds of sums and products, the same binary powering), each operation gets its depth in the
    graph, and all operations of one kind and depth are made in one vector operation. The SX graph
    is the same, node for node, as the scalar walk's.
    """

    def __init__(self, symbols: Mapping[sp.Symbol, ca.SX]):
        self.vals: list = []      # value index -> SX (None until made)
        self.depth: list[int] = []
        self.ops: list = []       # value index -> None (a leaf) or (kind, a, b)
        self.memo: dict[int, int] = {}
        self.keep: list[sp.Basic] = []
        self.symbols: dict[sp.Symbol, int] = {s: self._leaf(x) for s, x in symbols.items()}
        self._consts: dict[tuple, int] = {}

    def _leaf(self, x: ca.SX) -> int:
        self.vals.append(x)
        self.depth.append(0)
        self.ops.append(None)
        return len(self.vals) - 1

    def _const(self, v) -> int:
        key = (type(v), v)
        if key not in self._consts:
            self._consts[key] = self._leaf(ca.SX(v))
        return self._consts[key]

    def _op(self, kind: str, a: int, b: int | None = None) -> int:
        self.vals.append(None)
        self.depth.append(1 + max(self.depth[a], 0 if b is None else self.depth[b]))
        self.ops.append((kind, a, b))
        return len(self.vals) - 1

    def _fold(self, kind: str, args: list[int]) -> int:
        out = args[0]
        for a in args[1:]:
            out = self._op(kind, out, a)
        return out

    def _power(self, base: int, k: int) -> int:
        """``base**k`` for a positive integer k by binary powering: few multiplies, exact for negative bases."""
        result, sq = None, base
        while k:
            if k & 1:
                result = sq if result is None else self._op("mul", result, sq)
            k >>= 1
            if k:
                sq = self._op("mul", sq, sq)
        return result

    def _node(self, e: sp.Basic) -> int:
        if e.is_Number:
            return self._const(int(e) if e.is_Integer else float(e))
        if e is sp.pi or e is sp.E:
            return self._const(float(e))
        if e.is_Symbol:
            x = self.symbols.get(e)
            if x is None:
                raise TranslationError(f"free symbol {e} has no CasADi input")
            return x
        args = [self.memo[id(a)] for a in e.args]
        if e.is_Add:
            return self._fold("add", args)
        if e.is_Mul:
            return self._fold("mul", args)
        if e.is_Pow:
            x = e.exp
            if x.is_Integer:
                k = int(x)
                if k == 0:
                    return self._const(1)
                r = self._power(args[0], abs(k))
                return r if k > 0 else self._op("div", self._const(1), r)
            if x == sp.Rational(1, 2):
                return self._op("sqrt", args[0])
            if x == sp.Rational(-1, 2):
                return self._op("div", self._const(1), self._op("sqrt", args[0]))
            return self._op("pow", args[0], args[1])
        if e.func in _BINARY_FUNCS:
            return self._op(_BINARY_FUNCS[e.func], *args)
        f = FUNCTIONS.get(e.func)
        if f is not None:
            return self._op(e.func.__name__, *args)
        raise TranslationError(
            f"cannot translate sympy node {type(e).__name__} ({e!s:.80}) to CasADi; "
            f"supported: numbers, symbols, Add, Mul, Pow, {', '.join(k.__name__ for k in FUNCTIONS)}")

    def __call__(self, e: sp.Basic) -> int:
        memo = self.memo
        hit = memo.get(id(e))
        if hit is not None:
            return hit
        stack = [(e, False)]
        while stack:
            node, ready = stack.pop()
            if id(node) in memo:
                continue
            if not ready and node.args and not node.is_Number:
                stack.append((node, True))
                stack.extend((a, False) for a in node.args if id(a) not in memo)
                continue
            memo[id(node)] = self._node(node)
            self.keep.append(node)
        return memo[id(e)]

    def make(self, wanted: list[int]) -> list[ca.SX]:
        """The SX of the values ``wanted``, every operation they need made in vectors by depth and kind."""
        need = [False] * len(self.vals)
        stack = list(wanted)
        while stack:
            i = stack.pop()
            if need[i]:
                continue
            need[i] = True
            op = self.ops[i]
            if op is not None:
                stack.append(op[1])
                if op[2] is not None:
                    stack.append(op[2])
        groups: dict[tuple[int, str], list[int]] = {}
        for i, op in enumerate(self.ops):
            if op is not None and need[i]:
                groups.setdefault((self.depth[i], op[0]), []).append(i)
        vals = self.vals
        for (_, kind), idx in sorted(groups.items(), key=lambda kv: kv[0][0]):
            A = ca.vertcat(*[vals[self.ops[i][1]] for i in idx])
            if kind in _BINARY:
                R = _BINARY[kind](A, ca.vertcat(*[vals[self.ops[i][2]] for i in idx]))
            else:
                R = _UNARY[kind](A)
            for i, x in zip(idx, ca.vertsplit(R)):
                vals[i] = x
        return [vals[i] for i in wanted]
