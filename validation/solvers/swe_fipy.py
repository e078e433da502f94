"""Adapter: a case as a 1D shallow-water problem for the FiPy solver (``swe_fipy``).

The shallow-water model sees the case in plan: a flat channel between the tanks' inner walls, the initial
depth from the fluid blocks (cell averages), and the first moving body as a sluice gate whose opening is the
height of its lower edge above the floor. It has no tracked particles; it records levels at the gauges, the
depth-averaged velocity at the point probes (the model has no vertical structure: a probe reads the
column's u wherever it is under water), the front, the volumes in the regions, the energies, the mass and
the gate discharge. Cells have the width of the run's dx, so a dx ladder is a mesh ladder.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from validation.case import Case
from validation.results import provenance
from validation.results.format import build_results
from validation.schema.geometry import gate_opening
from validation.solvers.base import Progress, RunOutput, no_source_term
from validation.solvers.swe import GateSpec, SWEProblem, run_swe

SOLVER_VERSION = "swe-muscl-hll-2"


def initial_depth(case: Case, x_faces: np.ndarray) -> np.ndarray:
    """Cell-average depth [m] of the case's fluid blocks on the cells between ``x_faces``."""
    floor = min(t.origin[1] for t in case.tanks)
    depth = np.zeros(x_faces.size - 1)
    left, right = x_faces[:-1], x_faces[1:]
    for block in case.fluid_blocks:
        x0, x1 = block.origin[0], block.origin[0] + block.size[0]
        overlap = np.clip(np.minimum(right, x1) - np.maximum(left, x0), 0.0, None)
        depth += overlap / (right - left) * (block.origin[1] + block.size[1] - floor)
    return depth


class SWEFiPyAdapter:
    name = "swe_fipy"
    takes_faults = False
    takes_checkpoints = False
    backend = "fipy"

    def available(self) -> tuple[bool, str]:
        try:
            import fipy  # noqa: F401
        except ImportError as exc:
            return False, f"FiPy is not installed ({exc})"
        return True, ""

    def version(self) -> str:
        return f"{SOLVER_VERSION}+{self.backend}"

    def applies_to(self, case: Case) -> tuple[bool, str]:
        if case.manufactured is not None:
            return False, no_source_term("the shallow-water solver")
        if len(case.tanks) != 1:
            return False, "the shallow-water adapter models one channel (one tank)"
        if len(case.moving_bodies) > 1:
            return False, "the shallow-water model has one gate at most"
        return True, ""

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

        tank = case.tanks[0]
        x_min, x_max = tank.origin[0], tank.origin[0] + tank.size[0]
        n_cells = max(int(round((x_max - x_min) / dx)), 10)
        faces = np.linspace(x_min, x_max, n_cells + 1)
        gate = None
        if case.moving_bodies:
            body = case.moving_bodies[0]
            gate = GateSpec(
                x=body.origin[0] + 0.5 * body.size[0],
                opening=gate_opening(case),
                thickness=body.size[0],
            )
        problem = SWEProblem(
            x_min=x_min,
            x_max=x_max,
            n_cells=n_cells,
            h_initial=initial_depth(case, faces),
            gravity=case.gravity,
            t_end=t_end,
            output_dt=case.probes.output_dt,
            gate=gate,
            gauges_x=[g.x for g in case.probes.gauges],
            regions=[(r.x_min, r.x_max) for r in case.probes.regions],
            probes=[(p.x, p.y) for p in case.probes.points],
            front="front_position" in case.probes.global_quantities,
            rho0=case.fluid.rho0,
        )
        res = run_swe(problem, backend=self.backend)
        series: dict[str, np.ndarray] = {
            "kinetic_energy": res.kinetic_energy,
            "potential_energy": res.potential_energy,
            "mass": res.mass,
        }
        if case.probes.gauges:
            series["water_level"] = res.water_level
        if case.probes.points:
            series["velocity_x"] = res.velocity_x
            series["probe_valid"] = res.probe_valid
        if case.probes.regions:
            series["fluid_volume"] = res.fluid_volume
        if problem.front:
            series["front_position"] = res.front_position
        if gate is not None:
            series["gate_discharge"] = res.gate_discharge
        if progress is not None:
            progress(float(res.time[-1]), t_end, res.n_steps)
        ds = build_results(
            time=res.time,
            series=series,
            gauges=[(g.name, g.x) for g in case.probes.gauges],
            probes=[(p.name, p.x, p.y) for p in case.probes.points],
            regions=[(r.name, r.x_min, r.x_max) for r in case.probes.regions],
            attrs={
                "case": case.name,
                "case_sha256": case_sha256,
                "solver": self.name,
                "solver_version": self.version(),
                "git_commit": provenance.git_commit(),
                "dx": res.dx,
                "h": res.dx,
                "c0": float("nan"),
                "n_particles": res.n_cells,
                "n_steps": res.n_steps,
                "wall_time_s": res.wall_time_s,
                "stop_reason": res.stop_reason,
                "method": "1D shallow water, MUSCL-HLL, SSP-RK2, Swamee sluice gate; FiPy update",
            },
        )
        return RunOutput(results=ds, snapshots=None)
