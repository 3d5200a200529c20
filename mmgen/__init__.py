"""mmgen: a robot description becomes verified symbolic dynamics and fast C.

Quick use::

    import mmgen
    robot = mmgen.load_robot("mobile_manipulator")
    dyn = robot.dynamics()              # compiled C when a compiler exists
    M = dyn.M(q)                        # (7, 7) at joint positions q

See README.md for the command line (``mmgen info``, ``mmgen generate``).
"""

__version__ = "0.1.0"

from .errors import SpecError
from .robot import Robot, builtin_robots, load_robot
from .spec import RobotSpec

__all__ = ["SpecError", "Robot", "RobotSpec", "load_robot", "builtin_robots", "__version__"]
