"""When CasADi should take a function's forward derivatives through its Jacobian.

Inside a CasADi graph, a call of ``F`` asked for ``k`` forward directions is
evaluated either as ``k`` directional derivatives (``fwd1_F`` ``k`` times for a
compiled function) or as one full Jacobian ``jac_F`` times the ``k`` seeds.
CasADi decides by a rule of thumb (its options ``jac_penalty`` and
``ad_weight``) that does not know what either costs. mmgen does: it counts the
operations of ``F``'s forward derivative and of its Jacobian, and sets
``jac_penalty`` so that the Jacobian is taken when it costs fewer operations
than the ``k`` directions. On the README's trajectory optimisation each
interval's ``step_rk4`` is asked for 30 directions at every constraint
Jacobian; the Jacobian route made the compiled problem's constraint Jacobian
2.1-2.4 times faster and its L-BFGS iterations 1.5-1.7 times (two paired
runs on 2 cores).

A gradient (one adjoint direction) always stays an adjoint sweep, so that
second derivatives (ipopt's exact Hessian differentiates the gradient's sweep
forward) keep the compiled ``fwd1_adj1_F``. The derivative functions
themselves are never routed through a Jacobian (``der_options``): none of
theirs is compiled.

Both backends hand out their functions with these options, computed from the
same SX function, so that a problem on the compiled functions follows the
same arithmetic as on the SX ones.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping

import casadi as ca

__all__ = ["routing_options", "routed", "RoutedFunctions", "AD_WEIGHT"]

#: CasADi's default ``ad_weight``, set explicitly: the heuristics below assume it, and it also picks
#: forward or reverse mode where CasADi forms the Jacobian of an SX function (a larger weight made
#: the built-in robot's ``jac_M`` 34 % longer), so it must not move.
AD_WEIGHT = 0.33
#: Adjoint directions below which the adjoint rule never takes the Jacobian: a gradient (one
#: direction) stays an adjoint sweep, whose forward derivative is the compiled ``fwd1_adj1_F``.
_MIN_ADJOINTS = 1.5


def routing_options(f: ca.Function) -> dict:
    """CasADi options under which forward directions go through ``f``'s Jacobian when that is cheaper.

    CasADi takes ``k`` forward directions through the Jacobian when ``jac_penalty nnz_in < k`` or
    ``jac_penalty (1 - w) nnz_out < w k``, and ``k`` adjoint directions when ``jac_penalty
    nnz_out < k`` or ``jac_penalty w nnz_in < (1 - w) k`` (``w`` its ``ad_weight``). With ``r``
    the operations of ``f.jacobian()`` over those of ``f.forward(1)``, ``jac_penalty`` puts the
    forward switch at ``k > r``, unless that would send a single adjoint through the Jacobian:
    then the switch moves up until the adjoint one is at 1.5 (one adjoint stays a sweep).

    Parameters
    ----------
    f : casadi.Function
        An SX function.

    Returns
    -------
    dict
        ``jac_penalty``, ``ad_weight`` and ``der_options`` for ``casadi.Function`` or
        ``casadi.external``; empty for a function without inputs or outputs.
    """
    n_in, n_out = f.nnz_in(), f.nnz_out()
    if n_in == 0 or n_out == 0:
        return {}
    w = AD_WEIGHT
    ratio = f.jacobian().n_instructions() / max(1, f.forward(1).n_instructions())
    forward_scale = min(n_in, (1 - w) / w * n_out)  # forward switch at jac_penalty x this
    adjoint_scale = min(n_out, w / (1 - w) * n_in)  # adjoint switch at jac_penalty x this
    penalty = max(ratio / forward_scale, _MIN_ADJOINTS / adjoint_scale)
    return {"jac_penalty": penalty, "ad_weight": w, "der_options": {"jac_penalty": -1}}


def routed(f: ca.Function, options: dict | None = None) -> ca.Function:
    """``f`` (an SX function) rebuilt with :func:`routing_options` (or ``options``); the same expressions.

    Parameters
    ----------
    f : casadi.Function
    options : dict or None
        Precomputed :func:`routing_options` of ``f``.

    Returns
    -------
    casadi.Function
    """
    ins = f.sx_in()
    return ca.Function(f.name(), ins, f.call(ins), f.name_in(), f.name_out(),
                       routing_options(f) if options is None else options)


class RoutedFunctions(Mapping):
    """SX functions as ``backend="casadi"`` hands them out: :func:`routed`, each made on first use.

    Parameters
    ----------
    functions : mapping of str -> casadi.Function
        The registry's SX functions.
    """

    def __init__(self, functions: Mapping[str, ca.Function]):
        self._plain = dict(functions)
        self._made: dict[str, ca.Function] = {}
        self._lock = threading.Lock()

    def __getitem__(self, name: str) -> ca.Function:
        f = self._plain[name]
        with self._lock:
            if name not in self._made:
                self._made[name] = routed(f)
            return self._made[name]

    def __contains__(self, name) -> bool:
        return name in self._plain

    def __iter__(self):
        return iter(self._plain)

    def __len__(self) -> int:
        return len(self._plain)

    def __repr__(self) -> str:
        return f"RoutedFunctions({', '.join(self._plain)})"
