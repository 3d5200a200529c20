"""CasADi functions of a robot, kept in a registry that code generation reads.

Each :class:`Entry` holds a ``casadi.Function`` with named inputs and
outputs plus what a C header needs to document it (shapes, units, a one
line description, the name of its C convenience wrapper). Later stages
(controllers, closed-loop steps) add entries to the same
:class:`Registry`; code generation emits whatever the registry holds.

The dynamics entries, for a robot with n joints and np parameters:

============  ===========================  ==============================
name          inputs                       outputs
============  ===========================  ==============================
M             q, p                         M (n, n)
C             q, qd, p                     C (n, n), Christoffel form
Cqd           q, qd, p                     Cqd (n,) = C qd (Newton–Euler)
g             q, p                         g (n,)
rnea          q, qd, qdd, p                tau (n,)
fd            q, qd, tau, p                qdd (n,)
fk            q, p                         pos (3,)
jacobian      q, p                         J (3, n)
energy        q, qd, p                     T, V (scalars)
friction      qd, p                        tau_f (n,)
============  ===========================  ==============================

The Jacobian is ``jacobian``, not ``jac``: CasADi reserves ``jac`` as a
function name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Mapping

import casadi as ca
import sympy as sp

from .bridge import matrix_to_casadi
from .symbolic import SymbolicModel

__all__ = ["Port", "Entry", "Registry", "build_dynamics", "ldl_solve"]


@dataclass(frozen=True)
class Port:
    """One input or output of a generated function.

    Parameters
    ----------
    name : str
    shape : tuple of int
        ``(rows, cols)``; column vectors are ``(k, 1)``. Storage is
        column-major (CasADi's convention), which only matters for
        non-symmetric matrices such as ``J``.
    unit : str
    doc : str
    """

    name: str
    shape: tuple[int, int]
    unit: str
    doc: str
    example: tuple | None = None  # sensible values for example programs (gains)

    @property
    def size(self) -> int:
        return self.shape[0] * self.shape[1]


@dataclass(frozen=True)
class Entry:
    """A registered function: the CasADi object and its documentation."""

    function: ca.Function
    doc: str
    inputs: tuple[Port, ...]
    outputs: tuple[Port, ...]
    wrapper: str

    @property
    def name(self) -> str:
        return self.function.name()


class Registry(Mapping[str, Entry]):
    """Ordered collection of functions to evaluate and to emit as C."""

    def __init__(self) -> None:
        self._entries: dict[str, Entry] = {}

    def add(self, entry: Entry) -> Entry:
        if entry.name in self._entries:
            raise ValueError(f"function {entry.name!r} is already registered")
        taken = set(self._entries) | {e.wrapper for e in self._entries.values()}
        if entry.wrapper in taken or entry.wrapper == entry.name:
            raise ValueError(f"C wrapper name {entry.wrapper!r} of {entry.name!r} clashes with another C symbol")
        f = entry.function
        if [p.name for p in entry.inputs] != f.name_in() or [p.name for p in entry.outputs] != f.name_out():
            raise ValueError(f"ports of {entry.name!r} do not match the CasADi function's names")
        for i, p in enumerate(entry.inputs):
            if (f.size1_in(i), f.size2_in(i)) != p.shape:
                raise ValueError(f"{entry.name}: input {p.name} has shape {f.size_in(i)}, documented {p.shape}")
        self._entries[entry.name] = entry
        return entry

    def __getitem__(self, name: str) -> Entry:
        return self._entries[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def functions(self) -> dict[str, ca.Function]:
        return {k: e.function for k, e in self._entries.items()}


def ldl_solve(A: ca.SX, b: ca.SX) -> ca.SX:
    """Solve ``A x = b`` for symmetric positive definite ``A`` by LDL^T.

    No pivoting is needed for a positive definite matrix, so the
    factorisation is a fixed expression graph: square-root free, about
    n^3/6 multiply-adds, and structural zeros of ``A`` propagate (CasADi
    drops operations on exact zeros). Never forms ``A^-1``.
    """
    n = A.size1()
    L = [[None] * n for _ in range(n)]
    D = [None] * n
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d = d - L[j][k] * L[j][k] * D[k]
        D[j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s = s - L[i][k] * L[j][k] * D[k]
            L[i][j] = s / d
    y = [None] * n
    for i in range(n):  # L y = b
        s = b[i]
        for k in range(i):
            s = s - L[i][k] * y[k]
        y[i] = s
    x = [None] * n
    for i in reversed(range(n)):  # D L^T x = y
        s = y[i] / D[i]
        for k in range(i + 1, n):
            s = s - L[k][i] * x[k]
        x[i] = s
    return ca.vertcat(*x)


def build_dynamics(model: SymbolicModel, unit_of_joint: list[str]) -> Registry:
    """Translate a symbolic model into the registry of dynamics functions.

    Parameters
    ----------
    model : SymbolicModel
    unit_of_joint : list of str
        ``"m"`` or ``"rad"`` per joint, for the documentation.

    Returns
    -------
    Registry
    """
    n = model.q.shape[0]
    npar = len(model.params)
    q, qd, qdd, tau = (ca.SX.sym(nm, n) for nm in ("q", "qd", "qdd", "tau"))
    p = ca.SX.sym("p", npar)
    symbols: dict[sp.Symbol, ca.SX] = {}
    for i in range(n):
        symbols[model.q[i]] = q[i]
        symbols[model.qd[i]] = qd[i]
        symbols[model.qdd[i]] = qdd[i]
    for i, s in enumerate(model.params):
        symbols[s] = p[i]
    M, C, g, h, rnea, fk, J, T, V, fr = matrix_to_casadi(
        [model.M, model.C, model.g, model.h, model.tau, model.fk, model.J,
         sp.Matrix([model.T]), sp.Matrix([model.V]), model.friction], symbols)
    M, C, J = ca.densify(M), ca.densify(C), ca.densify(J)
    qdd_fd = ldl_solve(M, tau - h - g)

    units = ", ".join(f"{u}" for u in unit_of_joint)
    P = {
        "q": Port("q", (n, 1), f"[{units}]", "joint positions"),
        "qd": Port("qd", (n, 1), "m/s or rad/s per joint", "joint velocities"),
        "qdd": Port("qdd", (n, 1), "m/s^2 or rad/s^2 per joint", "joint accelerations"),
        "tau": Port("tau", (n, 1), "N or N m per joint", "joint forces and torques"),
        "p": Port("p", (npar, 1), "see the parameter table", "runtime parameter vector"
                  + ("" if npar else " (empty: parameters are baked in)")),
    }

    reg = Registry()

    def add(name, ins, outs, doc, wrapper):
        f = ca.Function(name, [symbols_in[i] for i in ins], [o[1] for o in outs],
                        list(ins), [o[0] for o in outs])
        reg.add(Entry(f, doc, tuple(P[i] for i in ins), tuple(o[2] for o in outs), wrapper))

    symbols_in = {"q": q, "qd": qd, "qdd": qdd, "tau": tau, "p": p}
    vec = ca.densify
    add("M", ("q", "p"), [("M", M, Port("M", (n, n), "kg, kg m, kg m^2", "mass matrix, symmetric positive definite"))],
        "Joint-space mass matrix M(q).", "mass_matrix")
    add("C", ("q", "qd", "p"), [("C", C, Port("C", (n, n), "kg/s, kg m/s, kg m^2/s", "Coriolis matrix from Christoffel symbols"))],
        "Coriolis/centrifugal matrix C(q, qd) with Mdot - 2C skew-symmetric.", "coriolis_matrix")
    add("Cqd", ("q", "qd", "p"), [("Cqd", vec(h), Port("Cqd", (n, 1), "N or N m", "velocity terms C(q, qd) qd"))],
        "Coriolis and centrifugal forces C(q, qd) qd (Newton-Euler).", "coriolis_forces")
    add("g", ("q", "p"), [("g", vec(g), Port("g", (n, 1), "N or N m", "gravity forces"))],
        "Gravity forces g(q).", "gravity_forces")
    add("rnea", ("q", "qd", "qdd", "p"), [("tau", vec(rnea), Port("tau", (n, 1), "N or N m", "joint forces"))],
        "Inverse dynamics tau = M qdd + C qd + g (recursive Newton-Euler).", "inverse_dynamics")
    add("fd", ("q", "qd", "tau", "p"), [("qdd", vec(qdd_fd), Port("qdd", (n, 1), "m/s^2 or rad/s^2", "joint accelerations"))],
        "Forward dynamics qdd = M^-1 (tau - C qd - g), by an LDL^T solve.", "forward_dynamics")
    add("fk", ("q", "p"), [("pos", vec(fk), Port("pos", (3, 1), "m", "end-effector position, world frame"))],
        "End-effector position.", "ee_position")
    add("jacobian", ("q", "p"), [("J", J, Port("J", (3, n), "m/rad or 1", "position Jacobian d pos / d q (column-major)"))],
        "End-effector position Jacobian.", "ee_jacobian")
    add("energy", ("q", "qd", "p"), [("T", vec(T), Port("T", (1, 1), "J", "kinetic energy")),
                                     ("V", vec(V), Port("V", (1, 1), "J", "potential energy, zero at the world origin"))],
        "Kinetic and potential energy.", "energies")
    add("friction", ("qd", "p"), [("tau_f", vec(fr), Port("tau_f", (n, 1), "N or N m", "joint friction, opposing motion"))],
        "Smooth joint friction (viscous, Coulomb, Stribeck).", "joint_friction")
    return reg
