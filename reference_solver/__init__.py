"""The suite's reference solver: weakly-compressible SPH for free-surface water (2D), compiled with numba.

Layers, each importing only the ones before it: ``layout`` (the rows of the particle arrays, the particle
kinds; imports nothing), ``kernels`` and ``eos`` (smoothing kernels, equations of state), ``options`` (every
named option and its integer id) -> ``equations`` (the SPH equations, pair by pair) and ``sources`` (a
manufactured solution's source terms, the scheme's stage 5) -> ``neighbours``
(cell-linked search, the one ``Grid``) -> ``scheme`` (the ordered stages of one rate evaluation) ->
``integrators`` (the compiled step loops, ``StepControls``) -> ``probes``, ``health`` -> ``initial_state``
(the particle arrays at t = 0) -> ``run_state`` (a run's whole state between two output times, which a
checkpoint holds) -> ``runner`` (``run``). ``config`` holds the plain dataclasses a run is
described with, and ``geometry`` builds simple particle lattices. The solver reads no files: ``validation/``
adapts a case to it.
"""

__version__ = "0.1.0"

from .numba_cache import invalidate_stale_cache, use_default_cache_dir  # noqa: E402

use_default_cache_dir()
invalidate_stale_cache()

from .config import FluidParticles, MovingBody, Probes, Setup, SolverConfig, WallParticles  # noqa: E402
from .geometry import fluid_block, rectangle_body, tank_walls  # noqa: E402
from .runner import RunResult, Snapshots, run, solver_version  # noqa: E402

__all__ = [
    "FluidParticles",
    "MovingBody",
    "Probes",
    "RunResult",
    "Setup",
    "Snapshots",
    "SolverConfig",
    "WallParticles",
    "__version__",
    "fluid_block",
    "rectangle_body",
    "run",
    "solver_version",
    "tank_walls",
]
