"""Stage 4, controllers: control laws built on the dynamics functions.

Enters: the dynamics :class:`~mmgen.functions.Registry` of a robot.
Leaves: a registry of the NTSMC, computed-torque, PID and SMC laws as CasADi
functions, their gain dataclasses (with the gain-vector layout), the
paper's eq. 21 bound and zeta design, and linearised closed loops for
python-control.
"""

from .design import RandomPerLink, UncertaintyFactor, Uniform, bound, observed_ratio, scaled_params
from .gains import CTCGains, NTSMCGains, PIDGains, SMCGains, per_joint
from .laws import CONTROLLERS, build_controllers, ctc_law, ntsmc_law, pid_law, sat, sig, smc_law
from .linear import Analysis, analyze, closed_loop, plant_statespace

__all__ = ["NTSMCGains", "CTCGains", "PIDGains", "SMCGains", "per_joint", "CONTROLLERS", "build_controllers", "sig",
           "sat", "ntsmc_law", "ctc_law", "pid_law", "smc_law", "Uniform", "RandomPerLink", "UncertaintyFactor",
           "bound", "observed_ratio", "scaled_params", "Analysis", "analyze", "closed_loop", "plant_statespace"]
