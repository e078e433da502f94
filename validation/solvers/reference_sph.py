"""Adapter: a case as a run of the suite's own WCSPH solver (``reference_sph``).

It builds particle lattices from the case's geometry (``reference_solver.geometry``), maps the case's fluid,
numerics and probes onto the solver's plain configuration objects, runs it and wraps its arrays in the
standard results format. Numerics ``overrides`` (a nightly variant: kernel, boundary, delta-SPH, ...) are
validated against the case schema before anything runs.
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from reference_solver import (
    FluidParticles,
    MovingBody,
    Probes,
    Setup,
    SolverConfig,
    WallParticles,
    numba_cache,
    run,
    solver_version,
)
from reference_solver.config import ManufacturedSolution
from reference_solver.faults import plant_fault
from reference_solver.geometry import rectangle_body, tank_walls
from reference_solver.kernels import KERNEL_RADIUS
from reference_solver.run_state import Checkpoints
from validation.case import Case, InitialFields, Numerics, case_constants
from validation.results import provenance
from validation.schema import geometry as geo
from validation.schema.ensemble import perturbed_positions
from validation.schema.expressions import compile_expression
from validation.schema.manufactured import solution_parameters
from validation.solvers.base import Progress, RunOutput, particle_run_output
from validation.theory.manufactured import fields as manufactured_fields


def apply_overrides(numerics: Numerics, overrides: dict[str, Any]) -> Numerics:
    """The case's numerics with ``overrides`` applied, validated by the schema (raises on a bad value)."""
    if not overrides:
        return numerics
    return Numerics.model_validate({**numerics.model_dump(), **overrides})


def h_over_dx(case: Case, numerics: Numerics, dx: float) -> float:
    """h / dx of a run at ``dx``: the ladder's h rule (``convergence.h_rule``) applied to ``numerics``."""
    return case.convergence.h_over_dx_at(dx, numerics)


def support_radius(case: Case, numerics: Numerics, dx: float) -> float:
    """Kernel support radius [m] of a run at ``dx``."""

    return KERNEL_RADIUS[numerics.kernel] * h_over_dx(case, numerics, dx) * dx


def build_setup(case: Case, dx: float, numerics: Numerics | None = None) -> Any:
    """Fluid, wall and body particles of ``case`` at spacing ``dx`` (reference_solver dataclasses).

    Fluid blocks follow the filling rule of :class:`validation.schema.parts.FluidBlock`
    (:func:`validation.schema.geometry.block_lattice`); plates get enough layers for the kernel support of
    ``numerics`` (the case's own by default) at ``dx``.
    """

    numerics = numerics or case.numerics
    constants = case_constants(case)
    fx, fy = [], []
    for block in case.fluid_blocks:
        text = case.initial.eta.get(block.name)
        eta = None if text is None else compile_expression(text, constants, InitialFields.VARIABLES["eta"])
        x, y = geo.block_lattice(block, dx, eta)
        fx.append(x)
        fy.append(y)
    wx, wy = [], []
    for tank in case.tanks:
        x, y, _, _ = tank_walls(tank.origin, tank.size, dx, tank.layers)
        wx.append(x)
        wy.append(y)
    support = support_radius(case, numerics, dx)
    for plate in case.plates:
        x, y = geo.plate_lattice(plate, dx, geo.plate_layers(plate, dx, support))
        wx.append(x)
        wy.append(y)
    bodies = []
    for body in case.moving_bodies:
        x, y = rectangle_body(body.origin, body.size, body.spacing)
        rows = body.motion or []
        bodies.append(
            MovingBody(
                name=body.name,
                x=x,
                y=y,
                motion_t=np.array([r.t for r in rows] or [0.0]),
                motion_dx=np.array([r.dx for r in rows] or [0.0]),
                motion_dy=np.array([r.dy for r in rows] or [0.0]),
                spacing=body.spacing,
                smoothing_time=body.smoothing_window(),
            )
        )
    x, y = np.concatenate(fx), np.concatenate(fy)
    if numerics.perturbation is not None:  # an ensemble member (validation.schema.ensemble)
        x, y = perturbed_positions(x, y, dx, numerics.perturbation)
    return Setup(
        fluid=FluidParticles(x, y, **initial_state(case, x, y, constants)),
        walls=WallParticles(np.concatenate(wx), np.concatenate(wy)) if wx else None,
        bodies=tuple(bodies),
    )


def initial_state(case: Case, x: np.ndarray, y: np.ndarray, constants: dict[str, float]) -> dict[str, Any]:
    """The ``initial`` fields at the fluid particles: vx, vy [m/s] and, from ``pressure``, rho [kg/m^3];
    with a manufactured solution, its velocity and density at t = 0 (``validation.theory.manufactured``).

    The density is the case's EOS inverted at the pressure (``reference_solver.eos.density_from_pressure``),
    particle by particle; a field the case leaves out is left to the solver (velocity zero, density its own
    initial state).
    """
    out: dict[str, Any] = {}
    if case.manufactured is not None:
        sp = solution_parameters(case)
        values = manufactured_fields(x, y, 0.0, sp)
        return {"vx": values[0], "vy": values[1], "rho": values[3]}
    for field in ("vx", "vy"):
        text = getattr(case.initial, field)
        if text is not None:
            out[field] = compile_expression(text, constants, InitialFields.VARIABLES[field])(x=x, y=y)
    if case.initial.pressure is not None:
        from reference_solver.eos import EOS_IDS, density_from_pressure

        p = compile_expression(case.initial.pressure, constants, InitialFields.VARIABLES["pressure"])(
            x=x, y=y
        )
        eos_id = EOS_IDS[case.fluid.eos.kind]
        p1, p2 = eos_parameters(case)
        rho0, c0 = case.fluid.rho0, case.c0
        rho = np.array([density_from_pressure(eos_id, float(pi), rho0, c0, p1, p2) for pi in p])
        if not np.all(np.isfinite(rho) & (rho > 0.0)):
            raise ValueError(
                f"case {case.name}: initial.pressure has no density under the case's EOS at some particle "
                "(a pressure below the EOS's lowest)"
            )
        out["rho"] = rho
    return out


def eos_parameters(case: Case) -> tuple[float, float]:
    """The solver's two EOS parameters (p1, p2) of the case's EOS (``reference_solver.eos``)."""
    return case.fluid.eos.solver_parameters()


def run_domain(case: Case, numerics: Numerics, dx: float) -> tuple[float, float, float, float]:
    """The box a fluid particle may not leave [m], which is also the period along a periodic axis.

    With ``domain.box``: the box itself along a periodic axis; along the others the box widened by the wall
    layers and two kernel supports. Without it: the tanks and their walls, plus a margin of two kernel
    supports, and open above to four tank heights (splashes at a wall may fly well above its top and fall
    back; a particle that leaves over a wall falls out through the bottom of this box)."""
    support = support_radius(case, numerics, dx)
    layers = [t.layers for t in case.tanks] + [geo.plate_layers(p, dx, support) for p in case.plates]
    margin = max(layers, default=0) * dx + 2.0 * support
    if case.space is not None and case.space.box is not None:
        x0, x1, y0, y1 = case.space.box
        mx = 0.0 if case.periodic("x") else margin
        my = 0.0 if case.periodic("y") else margin
        return (x0 - mx, x1 + mx, y0 - my, y1 + my)
    x0 = min(t.origin[0] for t in case.tanks) - margin
    x1 = max(t.origin[0] + t.size[0] for t in case.tanks) + margin
    y0 = min(t.origin[1] for t in case.tanks) - margin
    height = max(t.size[1] for t in case.tanks)
    y1 = max(t.origin[1] + t.size[1] for t in case.tanks) + 4.0 * height
    return (x0, x1, y0, y1)


def build_config(case: Case, numerics: Numerics, dx: float, t_end: float) -> Any:
    """The solver configuration of ``case`` at ``dx`` (h/dx and c0 fixed along a ladder)."""

    eos = case.fluid.eos
    p1, p2 = eos_parameters(case)
    band = numerics.health.density_band
    steady = numerics.steady_stop
    return SolverConfig(
        domain=run_domain(case, numerics, dx),
        dx=dx,
        c0=case.c0,
        t_end=t_end,
        output_dt=case.probes.output_dt,
        dim=case.dimension,
        h_over_dx=h_over_dx(case, numerics, dx),
        kernel=numerics.kernel,
        rho0=case.fluid.rho0,
        eos=eos.kind,
        eos_p1=p1,
        eos_p2=p2,
        gravity=(0.0, -case.gravity),
        body_force=case.body_force,
        periodic=(case.periodic("x"), case.periodic("y")),
        wall_slip=numerics.wall_slip,
        kernel_correction=numerics.kernel_correction,
        viscous_term=numerics.viscous_term,
        shifting=numerics.shifting.kind,
        shifting_coefficient=numerics.shifting.coefficient,
        shifting_max_fraction=numerics.shifting.max_fraction,
        alpha=numerics.alpha,
        beta=numerics.beta,
        viscosity=case.fluid.viscosity,
        delta_sph=numerics.delta_sph.kind,
        delta_coefficient=numerics.delta_sph.coefficient,
        boundary=numerics.boundary,
        integrator=numerics.integrator,
        cfl=numerics.cfl,
        snapshot_times=tuple(case.probes.snapshot_schedule(t_end)),
        density_band=(1.0 - band, 1.0 + band),
        density_band_fraction=numerics.health.density_fraction,
        dt_floor=numerics.health.dt_floor,
        steady_ke_fraction=steady.ke_fraction if steady else None,
        steady_window=steady.window if steady else 1.0,
        manufactured=manufactured_solution(case),
    )


def manufactured_solution(case: Case) -> ManufacturedSolution | None:
    """The solver's record of the case's manufactured solution (its constants the case's own), or None."""
    m = case.manufactured
    if m is None:
        return None
    p1, p2 = eos_parameters(case)
    x0, x1, y0, y1 = case.space.box
    return ManufacturedSolution(
        name=m.solution,
        velocity=m.velocity,
        pressure=m.pressure,
        background=m.background,
        length=x1 - x0,
        height=y1 - y0,
        rho0=case.fluid.rho0,
        c0=case.c0,
        eos=case.fluid.eos.kind,
        eos_p1=p1,
        eos_p2=p2,
        viscosity=case.fluid.viscosity,
    )


def compile_notice() -> str | None:
    """``compiling the solver (once per machine, about N s) ...`` when the numba cache is cold, else None.

    N is the last cold compile measured on this machine
    (:func:`reference_solver.numba_cache.expected_compile_s`).
    """

    if numba_cache.cache_is_warm():
        return None
    seconds = numba_cache.expected_compile_s()
    where = os.environ.get("NUMBA_CACHE_DIR", "__pycache__")
    return f"compiling the solver (once per machine, about {seconds:.0f} s; cached in {where})"


def build_probes(case: Case) -> Any:

    p = case.probes
    return Probes(
        gauge_names=tuple(g.name for g in p.gauges),
        gauge_x=tuple(g.x for g in p.gauges),
        point_names=tuple(q.name for q in p.points),
        point_x=tuple(q.x for q in p.points),
        point_y=tuple(q.y for q in p.points),
        tracked_names=tuple(q.name for q in p.tracked),
        tracked_x0=tuple(q.x for q in p.tracked),
        tracked_y0=tuple(q.y for q in p.tracked),
        region_names=tuple(r.name for r in p.regions),
        region_x_min=tuple(r.x_min for r in p.regions),
        region_x_max=tuple(r.x_max for r in p.regions),
        front_position="front_position" in p.global_quantities,
    )


class ReferenceSPHAdapter:
    name = "reference_sph"
    takes_faults = True
    takes_checkpoints = True

    def available(self) -> tuple[bool, str]:
        return True, ""

    def version(self) -> str:

        return solver_version()

    def applies_to(self, case: Case) -> tuple[bool, str]:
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
        fault: str = "none",
        checkpoints: Checkpoints | None = None,
        resume: dict[str, np.ndarray] | None = None,
    ) -> RunOutput:
        """Run ``case`` at ``dx`` to ``t_end``; ``fault`` plants a named defect of
        ``reference_solver.faults.FAULTS`` (Python only: no case file or override can name one).

        ``checkpoints`` hands the run's state to a callback now and then, ``resume`` continues from such a
        state (``reference_solver.run_state``); a resumed run gives the bits of one never stopped."""

        numerics = apply_overrides(case.numerics, overrides)
        setup = build_setup(case, dx, numerics)
        config = plant_fault(build_config(case, numerics, dx, t_end), fault)
        probes = build_probes(case)
        cold = not numba_cache.cache_is_warm()
        res = run(setup, config, probes, progress=progress, checkpoints=checkpoints, resume=resume)
        if cold:
            numba_cache.record_compile_time(res.compile_time_s)
        attrs = {
            "case": case.name,
            "case_sha256": case_sha256,
            "solver": self.name,
            "solver_version": self.version(),
            "git_commit": provenance.git_commit(),
            "dx": dx,
            "h": res.h,
            "c0": config.c0,
            "n_particles": res.n_particles,
            "n_fluid": res.n_fluid,
            "n_steps": res.n_steps,
            "wall_time_s": res.wall_time_s,
            "compile_time_s": res.compile_time_s,
            "dt_min": res.dt_min,
            "dt_median": res.dt_median,
            "dt_max": res.dt_max,
            "stop_reason": res.stop_reason,
            "kernel": numerics.kernel,
            "h_over_dx": config.h_over_dx,
            "h_rule": case.convergence.h_rule_label(),
            "boundary": numerics.boundary,
            "delta_sph": f"{numerics.delta_sph.kind}({numerics.delta_sph.coefficient:g})",
            "alpha": numerics.alpha,
            "integrator": numerics.integrator,
            "wall_slip": numerics.wall_slip,
            "kernel_correction": numerics.kernel_correction,
            "viscous_term": numerics.viscous_term,
            "shifting": f"{numerics.shifting.kind}({numerics.shifting.coefficient:g})",
            "periodic": " ".join(a for a in ("x", "y") if case.periodic(a)) or "none",
            "overrides": repr(overrides),
            "fault": fault,
        }
        snap = res.snapshots
        return particle_run_output(
            case,
            time=res.time,
            series=res.series,
            attrs=attrs,
            snapshot_times=snap.times,
            snapshot_fields={
                "x": snap.x,
                "y": snap.y,
                "vx": snap.vx,
                "vy": snap.vy,
                "rho": snap.rho,
                "p": snap.p,
            },
            kind=snap.kind,
            bodies=res.body_names,
        )
