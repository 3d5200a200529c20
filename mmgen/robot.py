"""The user-facing :class:`Robot` and :func:`load_robot`."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

import numpy as np

from .dynamics import Dynamics
from .errors import SpecError
from .functions import Registry, build_dynamics
from .io_toml import load_toml
from .params import ParamLayout, layout
from .spec import RobotSpec
from .symbolic import ParamMode, SymbolicModel, derive
from .urdf import load_urdf, to_urdf

__all__ = ["Robot", "load_robot", "builtin_robots"]

BACKENDS = ("casadi", "c")


def builtin_robots() -> list[str]:
    """Names of the robots shipped with mmgen."""
    folder = importlib.resources.files("mmgen") / "robots"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


class Robot:
    """A robot description with its derived models, derived once and cached.

    Parameters
    ----------
    spec : RobotSpec

    Attributes
    ----------
    spec : RobotSpec
    name : str
    n : int
        Number of joints.
    joint_names : list of str
    param_names : list of str
        Layout of the runtime parameter vector (see :mod:`mmgen.params`).
    params : (np,) array
        The default parameter vector, from the description.
    """

    def __init__(self, spec: RobotSpec):
        self.spec = spec
        self.layout: ParamLayout = layout(spec)
        self._symbolic: dict[str, SymbolicModel] = {}
        self._registry: dict[str, Registry] = {}

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def n(self) -> int:
        return self.spec.n

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.spec.joints]

    @property
    def joint_units(self) -> list[str]:
        """``"m"`` for prismatic and ``"rad"`` for revolute joints."""
        return ["m" if j.type == "prismatic" else "rad" for j in self.spec.joints]

    @property
    def param_names(self) -> list[str]:
        return list(self.layout.names)

    @property
    def params(self) -> np.ndarray:
        return self.layout.values.copy()

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, n={self.n}, source={self.spec.source!r})"

    def symbolic(self, params: ParamMode = "inputs") -> SymbolicModel:
        """The sympy model (M, C, g, tau, fk, J, energies), derived on first use."""
        if params not in self._symbolic:
            self._symbolic[params] = derive(self.spec, params)
        return self._symbolic[params]

    def registry(self, params: ParamMode = "inputs") -> Registry:
        """The CasADi functions of this robot with their documentation:
        the dynamics and the controllers built on them (what C generation emits)."""
        if params not in self._registry:
            from .controllers import add_controllers
            reg = build_dynamics(self.symbolic(params), self.joint_units)
            self._registry[params] = add_controllers(reg, self.n)
        return self._registry[params]

    def dynamics(self, params: ParamMode = "inputs", backend: str | None = None) -> Dynamics:
        """Numerical dynamics with a numpy API.

        Parameters
        ----------
        params : {"inputs", "baked"}
            ``inputs``: the functions take the parameter vector ``p``;
            ``baked``: the default values are constants in the code and ``p``
            is empty.
        backend : {"casadi", "c"} or None
            ``casadi``: CasADi's virtual machine. ``c``: generated C compiled
            with the system compiler and cached. None: ``c`` when a C
            compiler works, else ``casadi`` with one warning.

        Returns
        -------
        Dynamics
        """
        if params not in ("inputs", "baked"):
            raise ValueError(f"params must be 'inputs' or 'baked', got {params!r}")
        if backend is not None and backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS} or None, got {backend!r}")
        defaults = self.params if params == "inputs" else np.zeros(0)
        if backend is None or backend == "c":
            from .compile import compiled_functions, default_backend_is_c
            if backend == "c" or default_backend_is_c():
                # A warm cache hit needs no derivation: the registry is built
                # only if the library has to be compiled.
                funcs = compiled_functions(self, lambda: self.registry(params), params)
                return Dynamics(funcs, self.n, defaults, params, "c")
        return Dynamics(self.registry(params).functions(), self.n, defaults, params, "casadi")

    def with_params(self, p) -> "Robot":
        """A new robot whose description carries parameter vector ``p``.

        Use this to write a perturbed robot to a file or URDF; for
        evaluation with other parameters pass ``p`` to the functions instead.
        """
        return Robot(self.layout.apply(self.spec, p))

    def to_urdf(self) -> str:
        """An equivalent URDF document (see :func:`mmgen.urdf.to_urdf`)."""
        return to_urdf(self.spec)


def load_robot(robot: str | Path) -> Robot:
    """Load a built-in robot by name, or a ``.toml`` or ``.urdf`` file.

    Parameters
    ----------
    robot : str or Path
        ``"mobile_manipulator"`` (see :func:`builtin_robots`) or a path.

    Raises
    ------
    SpecError
        If the description is invalid or the file cannot be read.
    """
    s = str(robot)
    if s in builtin_robots():
        res = importlib.resources.files("mmgen") / "robots" / f"{s}.toml"
        with importlib.resources.as_file(res) as path:
            return Robot(load_toml(path))
    path = Path(s)
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return Robot(load_toml(path))
    if suffix == ".urdf":
        return Robot(load_urdf(path))
    raise SpecError(s, "<file>", f"not a built-in robot ({', '.join(builtin_robots())}) "
                                 "nor a .toml or .urdf file")
