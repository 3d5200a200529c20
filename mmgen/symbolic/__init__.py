"""Stage 2, symbolic: the rigid-body dynamics derived in sympy.

Enters: a :class:`mmgen.model.RobotSpec` and a parameter mode
(``inputs``: parameters are symbols; ``baked``: numbers).
Leaves: a :class:`SymbolicModel` of sympy matrices (M, C, Cqd, g, tau, fk,
J, energies, friction). Only sympy and numpy are used here.
"""

from .recursive import PARAM_MODES, ParamMode, SymbolicModel, derive

__all__ = ["SymbolicModel", "derive", "ParamMode", "PARAM_MODES"]
