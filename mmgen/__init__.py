"""mmgen: a robot description becomes verified symbolic dynamics and fast C.

Quick use::

    import mmgen
    robot = mmgen.load_robot("mobile_manipulator")
    dyn = robot.dynamics()              # compiled C when a compiler exists
    M = dyn.M(q)                        # (7, 7) at joint positions q

The package is a pipeline of stages, each a subpackage that imports only
from the stages before it: ``model`` -> ``symbolic`` -> ``functions`` ->
``controllers`` -> ``codegen`` -> ``sim`` -> ``robot`` (this façade) ->
``study`` -> ``bench`` -> ``cli``. See README.md, section "Layout".
"""

from ._version import __version__
from .errors import MmgenError, SpecError

__all__ = ["MmgenError", "SpecError", "Robot", "RobotSpec", "load_robot", "builtin_robots", "__version__"]

#: Public names imported on first use (PEP 562): `mmgen --version` and `--help` import this package, and
#: numpy, sympy and casadi together take over a second to import.
_LAZY = {"Robot": "robot", "load_robot": "robot", "builtin_robots": "robot", "RobotSpec": "model"}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib
        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'mmgen' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
