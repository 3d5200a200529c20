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
from .model import RobotSpec
from .robot import Robot, builtin_robots, load_robot

__all__ = ["MmgenError", "SpecError", "Robot", "RobotSpec", "load_robot", "builtin_robots", "__version__"]
