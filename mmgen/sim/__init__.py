"""Stage 6, sim: closed-loop simulation in compiled code.

Enters: a registry with dynamics and controllers, the run's constants
(parameter vectors, gains, :class:`~mmgen.model.Environment`) and sampled
inputs (reference, noise, payload schedule).
Leaves: :class:`Rollout` logs of whole runs made by one call into compiled
C (several runs per call with ``Simulator.run_batch``), their forward sensitivities to the gains (:mod:`.sensitivity`)
and the gradients of indices of their logs by the discrete adjoint (:mod:`.adjoint`, ``Simulator.adjoint``),
and the reference trajectory (:func:`resolve`). The one RK4 of mmgen is
:func:`rk4_step`, and :func:`rk4_manifold_step` its form on the joint models'
manifold, which :class:`PlantRollout` (the plant alone: torques in, states out) uses.
"""

from .adjoint import Adjoint
from .manifold import PlantRollout, PlantRun, rk4_manifold_step
from .plant import CONTROLLERS, build_step
from .rk4 import rk4, rk4_step
from .rollout import Rollout, SimulationDiverged, Simulator, check_divergence
from .sensitivity import Sensitivities
from .trajectory import PathSpec, Reference, path_position, resolve

__all__ = ["build_step", "CONTROLLERS", "rk4", "rk4_step", "Rollout", "SimulationDiverged", "Simulator",
           "check_divergence", "Sensitivities", "Adjoint", "PathSpec", "Reference", "path_position", "resolve",
           "PlantRollout", "PlantRun", "rk4_manifold_step"]
