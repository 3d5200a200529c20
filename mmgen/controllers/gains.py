"""Gain sets of the built-in controllers and their vector layout.

Each law is a CasADi function whose last input is one gain vector; the
dataclasses here are the only place that layout is written:
``to_vector`` packs, ``from_vector`` reads a numeric vector back, and
``unpack`` slices a vector (numpy or CasADi symbol alike) into named parts
for the laws. Per-joint gains may be scalars or sequences of n numbers.

Every gain set checks its values when it is made (finite, and the sign
rule of :data:`GAIN_RULES`), and ``to_vector`` checks the lengths against
the robot's n; a gain that breaks a rule raises ``ValueError`` naming the
class, the gain and the rule. Zero is allowed only where the law keeps its
meaning without that term: NTSMC's and SMC's ``zeta = 0`` (the equivalent
control alone), PID ``ki = 0`` (a PD controller) and ``kd = 0`` (no derivative
term). Scenario and tuned-gains files apply the same table
(:mod:`mmgen.study.scenario`), so a file is refused with a ``SpecError``
naming the file and field instead. Gain vectors handed to the laws or the
simulator directly are not checked: that is the way to study deliberately
unstable gains.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import NamedTuple

import numpy as np

__all__ = ["NTSMCGains", "CTCGains", "PIDGains", "SMCGains", "per_joint", "PID_FORMS", "GAIN_RULES",
           "gain_rule_violation", "SMC_LAMBDA"]

PID_FORMS = ("scaled", "literal")

#: The sign rule of every gain, controller -> gain -> (relation to 0, why). ``>``: strictly positive;
#: ``>=``: zero allowed, the law then works without that term.
GAIN_RULES: dict[str, dict[str, tuple[str, str]]] = {
    "ntsmc": {
        "beta": (">", "the sliding surface s = e + sig(edot)^(p/q) / beta needs it"),
        "zeta": (">=", "the switching gain; 0 leaves the equivalent control alone, a negative one pushes s away"),
        "phi": (">", "the boundary-layer thickness; sat(s / phi) divides by it"),
    },
    "ctc": {
        "k1": (">", "the error obeys e'' + K1 e' + K2 e = 0, asymptotically stable only with K1 > 0 and K2 > 0"),
        "k2": (">", "the error obeys e'' + K1 e' + K2 e = 0, asymptotically stable only with K1 > 0 and K2 > 0"),
    },
    "smc": {
        "lam": (">", "the sliding surface s = e + edot / lam needs it; on s = 0 the error decays as exp(-lam t)"),
        "zeta": (">=", "the switching gain; 0 leaves the equivalent control alone, a negative one pushes s away"),
        "phi": (">", "the boundary-layer thickness; sat(s / phi) divides by it"),
    },
    "pid": {
        "kp": (">", "the proportional term is what pulls the error back"),
        "ki": (">=", "0 gives a PD controller; a negative integral gain drives the error away"),
        "kd": (">=", "0 leaves out the derivative term; a negative one removes damping"),
    },
}


def gain_rule_violation(controller: str, name: str, value) -> str | None:
    """Why ``value`` breaks the rule of a gain (finite, a scalar or a flat sequence, the sign of :data:`GAIN_RULES`).

    Parameters
    ----------
    controller : {"ntsmc", "ctc", "pid"}
    name : str
        The gain, a key of ``GAIN_RULES[controller]``.
    value : float or sequence of float
        One value for every joint or one per joint, in the gain's unit.

    Returns
    -------
    str or None
        The broken rule in plain words (for ``ValueError`` or ``SpecError`` messages), None if it holds.
        Lengths are not checked here: they need the robot's n (:func:`per_joint`).
    """
    rel, why = GAIN_RULES[controller][name]
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return f"must be a number or a sequence of numbers (one per joint), got {value!r}"
    if a.ndim > 1:
        return f"must be a number or a flat sequence of numbers (one per joint), got an array of shape {a.shape}"
    if a.size == 0:
        return "must be a number or a sequence of numbers (one per joint), got an empty sequence"
    flat = a.ravel()

    def at(i: int) -> str:
        return f" at index {i} (counting from 0)" if a.ndim else ""

    bad = np.flatnonzero(~np.isfinite(flat))
    if bad.size:
        return f"must be finite, got {float(flat[bad[0]])!r}{at(int(bad[0]))}"
    bad = np.flatnonzero(flat <= 0 if rel == ">" else flat < 0)
    if bad.size:
        return f"must be {rel} 0 ({why}), got {flat[bad[0]]:g}{at(int(bad[0]))}"
    return None


def _check_gains(gains, controller: str) -> None:
    """Raise ValueError naming the class and gain when a gain of ``gains`` breaks its rule."""
    for name in GAIN_RULES[controller]:
        msg = gain_rule_violation(controller, name, getattr(gains, name))
        if msg:
            raise ValueError(f"{type(gains).__name__}.{name}: {msg}")


def per_joint(v, n: int, name: str) -> np.ndarray:
    """A scalar or n numbers as an (n,) array; ValueError naming ``name`` otherwise.

    Parameters
    ----------
    v : float or sequence of float
        One value for every joint, or n values.
    n : int
        Number of joints.
    name : str
        Name of the gain, used in the error message.

    Returns
    -------
    (n,) array

    Raises
    ------
    ValueError
        If ``v`` is neither a scalar nor of length n, or has a non-finite entry.
    """
    a = np.asarray(v, dtype=float)
    a = np.full(n, float(a)) if a.ndim == 0 else a
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have {n} entries, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def _tuple(a) -> tuple | float:
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else tuple(float(x) for x in a)


class NTSMCParts(NamedTuple):
    """Slices of an NTSMC gain vector: beta, zeta, phi (n each), p/q and q/p."""

    beta: object
    zeta: object
    phi: object
    ratio: object
    inv_ratio: object


class CTCParts(NamedTuple):
    """Slices of a CTC gain vector: K1, K2 (n each)."""

    k1: object
    k2: object


class SMCParts(NamedTuple):
    """Slices of an SMC gain vector: lam, zeta, phi (n each)."""

    lam: object
    zeta: object
    phi: object


class PIDParts(NamedTuple):
    """Slices of a PID gain vector: Kp, Ki, Kd (n each) and the scaled flag (0 or 1)."""

    kp: object
    ki: object
    kd: object
    scaled: object


@dataclass(frozen=True)
class NTSMCGains:
    """NTSMC gains; per-joint arrays (n,) or scalars. Paper defaults.

    Parameters
    ----------
    p, q : int
        Odd positive integers with 1 < p/q < 2.
    beta : float or (n,)
        > 0, units (m or rad)^(1 - p/q) s^(p/q) per joint.
    zeta : float or (n,)
        Switching gain, m/s^2 or rad/s^2, >= 0 (0: the equivalent control alone).
    phi : float or (n,)
        Boundary-layer thickness of s, m or rad, > 0.

    Raises
    ------
    ValueError
        When made with p, q or a gain that breaks its rule (:data:`GAIN_RULES`), naming it.
    """

    p: int = 5
    q: int = 3
    beta: object = 8.0
    zeta: object = 15.0
    phi: object = 0.009

    def __post_init__(self):
        if not (self.p > self.q > 0 and self.p % 2 == 1 and self.q % 2 == 1 and self.p < 2 * self.q):
            raise ValueError(f"NTSMCGains.p, q: must be odd positive integers with 1 < p/q < 2, got p={self.p}, "
                             f"q={self.q}")
        _check_gains(self, "ntsmc")

    @staticmethod
    def size(n: int) -> int:
        """Length of the gain vector for n joints.

        Parameters
        ----------
        n : int
        """
        return 3 * n + 2

    def to_vector(self, n: int) -> np.ndarray:
        """``[beta (n), zeta (n), phi (n), p/q, q/p]``, the ``gains`` input of ``ntsmc``.

        Parameters
        ----------
        n : int
            Number of joints; scalar gains are repeated n times.

        Returns
        -------
        (3n + 2,) array

        Raises
        ------
        ValueError
            If a per-joint gain has the wrong length (the values were checked when the gains were made).
        """
        beta, zeta, phi = (per_joint(getattr(self, k), n, k) for k in ("beta", "zeta", "phi"))
        return np.concatenate([beta, zeta, phi, [self.p / self.q, self.q / self.p]])

    @classmethod
    def from_vector(cls, v, n: int) -> "NTSMCGains":
        """Inverse of :meth:`to_vector` (p and q recovered as the smallest odd pair).

        Parameters
        ----------
        v : (3n + 2,) array
        n : int
        """
        parts = cls.unpack(np.asarray(v, dtype=float), n)
        r = Fraction(float(parts.ratio)).limit_denominator(99)
        return cls(p=r.numerator, q=r.denominator, beta=_tuple(parts.beta), zeta=_tuple(parts.zeta),
                   phi=_tuple(parts.phi))

    @staticmethod
    def unpack(v, n: int) -> NTSMCParts:
        """Named slices of a gain vector (numpy array or CasADi symbol).

        Parameters
        ----------
        v : array or casadi symbol
            The gain vector.
        n : int
        """
        return NTSMCParts(v[:n], v[n:2 * n], v[2 * n:3 * n], v[3 * n], v[3 * n + 1])


#: SMC's default lam, 1/s: sqrt(zeta / phi) for NTSMC's paper zeta (15) and phi (0.009), which makes the error
#: inside the layer critically damped (see :class:`SMCGains`), rounded.
SMC_LAMBDA = 40.8


@dataclass(frozen=True)
class SMCGains:
    """Conventional (linear-surface) sliding-mode gains; per-joint arrays (n,) or scalars.

    The surface is ``s = e + edot / lam`` (position units, so that ``phi``
    is the same kind of layer as NTSMC's; ``lam s = edot + lam e`` is the
    textbook form). Inside the layer the error obeys
    ``e'' + (lam + zeta / (lam phi)) e' + (zeta / phi) e = 0``: the same
    stiffness ``zeta / phi`` as NTSMC's layer, critically damped at
    ``lam = sqrt(zeta / phi)``. The defaults are that analogue of the
    paper's NTSMC (its zeta and phi, lam = :data:`SMC_LAMBDA`); the paper
    prints no SMC gains.

    Parameters
    ----------
    lam : float or (n,)
        Slope of the surface, 1/s, > 0.
    zeta : float or (n,)
        Switching gain, m/s^2 or rad/s^2, >= 0.
    phi : float or (n,)
        Boundary-layer thickness of s, m or rad, > 0.

    Raises
    ------
    ValueError
        When made with a gain that breaks its rule (:data:`GAIN_RULES`), naming it.
    """

    lam: object = SMC_LAMBDA
    zeta: object = 15.0
    phi: object = 0.009

    def __post_init__(self):
        _check_gains(self, "smc")

    @staticmethod
    def size(n: int) -> int:
        """Length of the gain vector for n joints.

        Parameters
        ----------
        n : int
        """
        return 3 * n

    def to_vector(self, n: int) -> np.ndarray:
        """``[lam (n), zeta (n), phi (n)]``, the ``gains`` input of ``smc``.

        Parameters
        ----------
        n : int
            Number of joints; scalar gains are repeated n times.

        Returns
        -------
        (3n,) array

        Raises
        ------
        ValueError
            If a gain has the wrong length (the values were checked when the gains were made).
        """
        return np.concatenate([per_joint(getattr(self, k), n, k) for k in ("lam", "zeta", "phi")])

    @classmethod
    def from_vector(cls, v, n: int) -> "SMCGains":
        """Inverse of :meth:`to_vector`.

        Parameters
        ----------
        v : (3n,) array
        n : int
        """
        parts = cls.unpack(np.asarray(v, dtype=float), n)
        return cls(lam=_tuple(parts.lam), zeta=_tuple(parts.zeta), phi=_tuple(parts.phi))

    @staticmethod
    def unpack(v, n: int) -> SMCParts:
        """Named slices of a gain vector (numpy array or CasADi symbol).

        Parameters
        ----------
        v : array or casadi symbol
            The gain vector.
        n : int
        """
        return SMCParts(v[:n], v[n:2 * n], v[2 * n:3 * n])


@dataclass(frozen=True)
class CTCGains:
    """Computed-torque gains (paper defaults): K1 in 1/s and K2 in 1/s^2 per joint.

    With the exact model the error obeys ``e'' + K1 e' + K2 e = 0`` on
    every joint, asymptotically stable only when both gains are positive,
    so both must be > 0.

    Parameters
    ----------
    k1 : float or (n,)
        K1, velocity-error gain, 1/s, > 0.
    k2 : float or (n,)
        K2, position-error gain, 1/s^2, > 0.

    Raises
    ------
    ValueError
        When made with a gain that is not finite or not positive, naming it.
    """

    k1: object = 4.56
    k2: object = 6.32

    def __post_init__(self):
        _check_gains(self, "ctc")

    @staticmethod
    def size(n: int) -> int:
        """Length of the gain vector for n joints.

        Parameters
        ----------
        n : int
        """
        return 2 * n

    def to_vector(self, n: int) -> np.ndarray:
        """``[K1 (n), K2 (n)]``, the ``gains`` input of ``ctc``.

        Parameters
        ----------
        n : int
            Number of joints; scalar gains are repeated n times.

        Returns
        -------
        (2n,) array

        Raises
        ------
        ValueError
            If a gain has the wrong length (the values were checked when the gains were made).
        """
        return np.concatenate([per_joint(self.k1, n, "k1"), per_joint(self.k2, n, "k2")])

    @classmethod
    def from_vector(cls, v, n: int) -> "CTCGains":
        """Inverse of :meth:`to_vector`.

        Parameters
        ----------
        v : array
            The gain vector.
        n : int
        """
        parts = cls.unpack(np.asarray(v, dtype=float), n)
        return cls(k1=_tuple(parts.k1), k2=_tuple(parts.k2))

    @staticmethod
    def unpack(v, n: int) -> CTCParts:
        """Named slices of a gain vector (numpy array or CasADi symbol).

        Parameters
        ----------
        v : array or casadi symbol
            The gain vector.
        n : int
        """
        return CTCParts(v[:n], v[n:2 * n])


@dataclass(frozen=True)
class PIDGains:
    """PID gains (paper defaults) and the reading of their units.

    Signs: ``kp > 0``, ``ki >= 0`` (0 is a PD controller) and ``kd >= 0``
    (0 leaves out the derivative term). These are necessary, not
    sufficient: on one decoupled joint of the scaled form the closed loop
    ``s^3 + kd s^2 + kp s + ki`` is stable only when also ``kd kp > ki``,
    which is not enforced, since the joints' coupling changes it.

    Parameters
    ----------
    kp, ki, kd : float or (n,)
        ``form = "scaled"``: acceleration gains, 1/s^2, 1/s^3, 1/s;
        ``form = "literal"``: force gains, N/m (N m/rad), N/(m s), N s/m.
    form : {"scaled", "literal"}

    Raises
    ------
    ValueError
        When made with an unknown form or a gain that is not finite or breaks its sign rule, naming it.
    """

    kp: object = 6.5
    ki: object = 3.5
    kd: object = 1.25
    form: str = "scaled"

    def __post_init__(self):
        if self.form not in PID_FORMS:
            raise ValueError(f"PID form must be 'scaled' or 'literal', got {self.form!r}")
        _check_gains(self, "pid")

    @staticmethod
    def size(n: int) -> int:
        """Length of the gain vector for n joints.

        Parameters
        ----------
        n : int
        """
        return 3 * n + 1

    def to_vector(self, n: int) -> np.ndarray:
        """``[Kp (n), Ki (n), Kd (n), scaled (1)]``, the ``gains`` input of ``pid``.

        Parameters
        ----------
        n : int
            Number of joints; scalar gains are repeated n times.

        Returns
        -------
        (3n + 1,) array
            The last entry is 1.0 for ``form = "scaled"`` and 0.0 for ``"literal"``.

        Raises
        ------
        ValueError
            If a gain has the wrong length (the values were checked when the gains were made).
        """
        return np.concatenate([per_joint(self.kp, n, "kp"), per_joint(self.ki, n, "ki"),
                               per_joint(self.kd, n, "kd"), [1.0 if self.form == "scaled" else 0.0]])

    @classmethod
    def from_vector(cls, v, n: int) -> "PIDGains":
        """Inverse of :meth:`to_vector`.

        Parameters
        ----------
        v : array
            The gain vector.
        n : int
        """
        parts = cls.unpack(np.asarray(v, dtype=float), n)
        return cls(kp=_tuple(parts.kp), ki=_tuple(parts.ki), kd=_tuple(parts.kd),
                   form="scaled" if float(parts.scaled) else "literal")

    @staticmethod
    def unpack(v, n: int) -> PIDParts:
        """Named slices of a gain vector (numpy array or CasADi symbol).

        Parameters
        ----------
        v : array or casadi symbol
            The gain vector.
        n : int
        """
        return PIDParts(v[:n], v[n:2 * n], v[2 * n:3 * n], v[3 * n])
