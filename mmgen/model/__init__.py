"""Stage 1, the model: a robot description, read and checked once.

Enters: a built-in robot name, a TOML file or a URDF file.
Leaves: a frozen, validated :class:`RobotSpec`, its parameter layout
(:class:`ParamLayout`), the :class:`ModelInfo` that code generation needs,
and the :class:`Environment` of a run. Nothing here knows sympy or CasADi.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

from ..errors import SpecError
from .environment import Environment, PlantLimits, disturbance_force
from .info import ModelInfo
from .params import ParamLayout, layout
from .spec import RobotSpec, validate
from .toml_reader import load_toml
from .urdf import load_urdf, to_urdf

__all__ = ["RobotSpec", "ParamLayout", "ModelInfo", "Environment", "PlantLimits", "disturbance_force", "layout",
           "validate", "load_spec", "builtin_robots", "to_urdf"]


def builtin_robots() -> list[str]:
    """Names of the robots shipped with mmgen."""
    folder = importlib.resources.files(__name__) / "robots"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_spec(robot: str | Path, **urdf_options) -> RobotSpec:
    """Read a built-in robot by name, or a ``.toml`` or ``.urdf`` file.

    Parameters
    ----------
    robot : str or Path
        A name from :func:`builtin_robots`, or the path of a ``.toml`` or
        ``.urdf`` file (chosen by its suffix).
    **urdf_options
        ``ee``, ``root``, ``tip``, ``mimic``, ``snap`` for a URDF file (see
        :func:`mmgen.model.urdf.parse_urdf`).

    Returns
    -------
    RobotSpec
        The validated description.

    Raises
    ------
    SpecError
        If the description is invalid or the file cannot be read.
    """
    s = str(robot)
    is_urdf = Path(s).suffix.lower() == ".urdf"
    if urdf_options and not is_urdf:
        raise SpecError(s, "<options>", f"{', '.join(sorted(urdf_options))}: these options apply to URDF files; "
                                       "a TOML description names its end effector itself")
    if s in builtin_robots():
        res = importlib.resources.files(__name__) / "robots" / f"{s}.toml"
        with importlib.resources.as_file(res) as path:
            return load_toml(path)
    path = Path(s)
    suffix = path.suffix.lower()
    if suffix == ".toml":
        return load_toml(path)
    if suffix == ".urdf":
        return load_urdf(path, **urdf_options)
    raise SpecError(s, "<file>", f"not a built-in robot ({', '.join(builtin_robots())}) "
                                 "nor a .toml or .urdf file")
