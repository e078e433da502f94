"""The adapter protocol shared by every solver."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import xarray as xr

from validation.case import Case
from validation.results.format import build_results, build_snapshots

#: progress(t, t_end, n_steps): called by a solver at its output times.
Progress = Callable[[float, float, int], None]


def no_source_term(solver: str) -> str:
    """Why ``solver`` is n/a on a case with a manufactured solution (``Case.manufactured``): the forced
    equations need source terms that only the reference solver adds (``reference_solver.sources``)."""
    return (
        f"{solver} takes no source term, which the case's manufactured solution needs "
        "(validation/theory/manufactured.py)"
    )


class SolverUnavailable(RuntimeError):
    """The solver cannot run here (e.g. an optional package is not installed); the message says why."""


@dataclass
class RunOutput:
    """What an adapter returns: the results Dataset and, for particle solvers, the snapshots."""

    results: xr.Dataset
    snapshots: xr.Dataset | None = None


class SolverAdapter(Protocol):
    name: str
    #: Whether ``run`` takes a planted defect (``fault=``, :mod:`reference_solver.faults`): declared, so that
    #: the run store never probes the method's signature.
    takes_faults: bool
    #: Whether ``run`` writes checkpoints and resumes from one (``checkpoints=``, ``resume=``,
    #: :mod:`reference_solver.run_state`; :mod:`validation.runs.checkpoint`).
    takes_checkpoints: bool

    def available(self) -> tuple[bool, str]:
        """Whether the solver can run here, and if not, why."""

    def version(self) -> str:
        """The solver's version string (part of the key that decides whether a run is reused)."""

    def applies_to(self, case: Case) -> tuple[bool, str]:
        """Whether the solver can model this case, and if not, why."""

    def run(
        self,
        case: Case,
        *,
        dx: float,
        t_end: float,
        overrides: dict[str, Any],
        case_sha256: str,
        progress: Progress | None = None,
    ) -> RunOutput:
        """Run ``case`` at spacing ``dx`` to ``t_end`` with numerics ``overrides``."""


#: Integral quantities a case may choose not to record (``probes.global_quantities``).
OPTIONAL_GLOBALS = (
    "kinetic_energy",
    "potential_energy",
    "mass",
    "momentum_x",
    "momentum_y",
    "front_position",
)


def particle_run_output(
    case: Case,
    *,
    time: np.ndarray,
    series: dict[str, np.ndarray],
    attrs: dict[str, Any],
    snapshot_times: np.ndarray,
    snapshot_fields: dict[str, np.ndarray],
    kind: np.ndarray,
    bodies: Sequence[str] | None = None,
) -> RunOutput:
    """The results and snapshots of a particle solver's run, keeping the quantities the case asks for.

    ``bodies`` names the columns of ``body_displacement_*`` (default: the case's moving bodies, in file
    order, the order in which ``reference_sph.build_setup`` lays them out)."""
    wanted = set(case.probes.global_quantities)
    kept = {k: v for k, v in series.items() if k not in OPTIONAL_GLOBALS or k in wanted}
    p = case.probes
    results = build_results(
        time=time,
        series=kept,
        gauges=[(g.name, g.x) for g in p.gauges],
        probes=[(q.name, q.x, q.y) for q in p.points],
        tracked=[(q.name, q.x, q.y) for q in p.tracked],
        regions=[(r.name, r.x_min, r.x_max) for r in p.regions],
        bodies=_body_names(case, kept, bodies),
        attrs=attrs,
    )
    snapshots = None
    if np.asarray(snapshot_times).size:
        snapshots = build_snapshots(
            times=snapshot_times,
            fields=snapshot_fields,
            kind=kind,
            attrs={"case": case.name, "solver": attrs.get("solver", ""), "dx": attrs.get("dx", 0.0)},
        )
    return RunOutput(results=results, snapshots=snapshots)


def _body_names(case: Case, series: dict[str, np.ndarray], bodies: Sequence[str] | None) -> list[str]:
    """The ``body`` coordinate: only when the run recorded body displacements."""
    if "body_displacement_x" not in series:
        return []
    return list(bodies) if bodies is not None else [b.name for b in case.moving_bodies]
