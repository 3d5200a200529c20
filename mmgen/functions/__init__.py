"""Stage 3, functions: the symbolic model as CasADi functions.

Enters: a :class:`mmgen.symbolic.SymbolicModel`.
Leaves: a :class:`Registry` of documented ``casadi.Function`` objects
(one name per function, from the table :data:`DYNAMICS`), and
:class:`Dynamics`, their numpy-facing evaluation. The sympy -> CasADi
translation (:mod:`.bridge`) lives here.
"""

from .bridge import matrix_to_casadi, to_casadi
from .dynamics import DYNAMICS, build_dynamics, ldl_solve, state_ports
from .numeric import Dynamics, FastFunction
from .registry import Entry, Port, Registry, c_name, casadi_name, op_count

__all__ = ["Registry", "Entry", "Port", "op_count", "c_name", "casadi_name", "DYNAMICS", "build_dynamics",
           "ldl_solve", "state_ports", "Dynamics", "FastFunction", "to_casadi", "matrix_to_casadi"]
