"""The runner: builds the particle arrays, owns the time loop between outputs, samples probes, checks health.

``run(setup, config, probes)`` is the solver's entry point. It

1. lays out all particles (fluid, fixed walls, moving bodies) in the arrays of ``reference_solver.layout``
   and starts still water in equilibrium (``reference_solver.initial_state``);
2. translates the config's named options into the scheme's constants (``SchemeParams``) and the step
   loop's controls (``StepControls``);
3. compiles the numba code on a tiny system first and reports that time separately (``compile_time_s``);
4. evaluates the rates at t = 0, then calls the compiled step loop (``integrators.advance``) from one output
   time to the next, checking the state (``reference_solver.health``) and sampling the probes at each;
5. stops at ``t_end``, at a steady state, or at the first failed check, returning everything recorded up to
   the last good output and the reason as a sentence; it never raises from the time loop.

With ``checkpoints`` (``run_state.Checkpoints``) it hands its whole state (``run_state.capture``) to a
callback every so many seconds of wall time, at an output time; ``resume`` continues a run from such a state
(``run_state.restore``) and gives the same bits as the run never stopped. Neither changes the arithmetic: a
checkpoint only copies the arrays, and a resumed run rebuilds the system as a fresh one does and then
overwrites its state.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numba
import numpy as np

from . import __version__
from .config import FluidParticles, MovingBody, Probes, Setup, SolverConfig, WallParticles
from .health import SteadyState, check_state, crossing_reason, dt_floor_reason, non_finite_field
from .initial_state import default_domain, initial_arrays
from .integrators import (
    STATUS_CROSSED,
    STATUS_DT_FLOOR,
    STATUS_LOG_FULL,
    STATUS_NOT_FINITE,
    StepControls,
    advance,
    body_boxes,
    set_body_kinematics,
    wrap_positions,
)
from .layout import (
    F_AUX_RHO,
    F_AX,
    F_AY,
    F_DRHO,
    F_L11,
    F_L22,
    F_MASS,
    F_P,
    F_P_RHO2,
    F_RHO,
    F_VX,
    F_VY,
    F_WVX,
    F_WVY,
    F_X,
    F_X_SORT,
    F_Y,
    F_Y_SORT,
    FLUID,
    T_BODY,
    T_ID,
    T_KIND,
)
from .loop_compiler import PairLoop, compiled_pair_loop, pair_loop_type
from .motion import body_state, pack_tables
from .neighbours import CELL_SKIN, Grid
from .numba_cache import source_digest
from .options import BOUNDARY_ADAMI, INTEGRATOR_VERLET, option_id
from .pair_lists import make_sort_buffers
from .params import SchemeParams
from .probes import ProbeSampler
from .run_state import Checkpoints, RunLog, capture, restore
from .scheme import equation_of_state, evaluate_rates
from .shifting import ShiftParams
from .sources import NO_SOURCE, SOURCE_IDS, SourceParams, add_source_rates
from .thin_bodies import body_thickness, make_face_states, set_body_lines
from .variant import LoopVariant, loop_variant

DT_LOG_CHUNK = 4096
"""Step sizes recorded per call of the compiled step loop (the loop returns when the log is full)."""


@dataclass
class Snapshots:
    """Full particle states at the snapshot times, in the original particle order (fluid, walls, bodies).

    ``x``, ``y``, ``vx``, ``vy``, ``rho``, ``p`` have shape (n_snapshots, n_particles) [SI]; ``kind`` is 0
    fluid, 1 fixed wall, 2 moving body.
    """

    times: np.ndarray
    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    rho: np.ndarray
    p: np.ndarray
    kind: np.ndarray


@dataclass
class RunResult:
    """Everything a run produced; ``series`` uses the variable names of ``docs/results_format.md``.

    ``series`` holds ``kinetic_energy``, ``potential_energy``, ``mass``, ``momentum_x``, ``momentum_y``
    (n_out,) and, as configured, ``water_level`` (n_out, n_gauges), ``velocity_x``, ``velocity_y``,
    ``pressure``, ``probe_valid`` (n_out, n_points), ``tracked_x``, ``tracked_y``, ``tracked_vx``,
    ``tracked_vy`` (n_out, n_tracked), ``front_position`` (n_out,), ``fluid_volume`` (n_out, n_regions)
    and, where the setup has moving bodies, ``body_displacement_x``, ``body_displacement_y``
    (n_out, n_bodies), the bodies in the order of ``body_names``.
    """

    time: np.ndarray
    series: dict[str, np.ndarray]
    snapshots: Snapshots
    stop_reason: str
    n_steps: int
    wall_time_s: float
    compile_time_s: float
    dt_min: float
    dt_median: float
    dt_max: float
    n_particles: int
    n_fluid: int
    dx: float
    h: float
    c0: float
    probes: Probes
    body_names: tuple[str, ...] = ()
    solver_version: str = field(default_factory=lambda: solver_version())


def solver_version() -> str:
    """Version of the reference solver: the release and a digest of its sources (``0.1.0+1a2b3c4d5e``),
    so that a finished run is reused only by the code that produced it."""
    return f"{__version__}+{source_digest()[:10]}"


class System:
    """The particle arrays and everything the compiled loop needs, built from a setup and a config."""

    def __init__(self, setup: Setup, config: SolverConfig, variant: LoopVariant | None = None) -> None:
        arrays = initial_arrays(setup, config)
        if setup.fluid.rho is not None:
            _set_given_density(arrays.fields, setup.fluid.rho, config)
        arrays.fields[F_MASS, : arrays.n_fluid] *= config.faults.mass_factor
        self.fields = arrays.fields
        self.tags = arrays.tags
        self.n_fluid = arrays.n_fluid
        self.body_names = [body.name for body in setup.bodies]
        self.motion = (*_motion_tables(setup.bodies), arrays.box0)
        radius = config.support_radius
        n = self.fields.shape[1]
        self.domain = config.domain or default_domain(self.fields[F_X], self.fields[F_Y], radius)
        self.periodic = config.periodic
        self.grid = Grid.with_skin(self.domain, radius, config.periodic)
        if any(config.periodic):
            _check_periodic_walls(self.fields, self.tags, self.domain, config.periodic)
            wrap_positions(self.fields, self.tags[T_KIND], self.grid)
        self.buffers = make_sort_buffers(n, self.grid, 0.5 * CELL_SKIN * radius, radius)
        self.crossed = np.empty(n, dtype=np.int64)
        thin = option_id("boundary", config.boundary) == BOUNDARY_ADAMI and not config.faults.two_sided_bodies
        thickness = [body_thickness(b.x, b.y, b.spacing) for b in setup.bodies] if thin else []
        self.variant = variant or self.variant_of(setup, config)
        """The configuration the pair loop is compiled for (``reference_solver.variant``); the warm-up's tiny
        system is given the run's, so that it compiles the loop the run calls."""
        self.faces = make_face_states(n, thickness)
        self.prm = scheme_params(config)
        self.pair_loop = compiled_pair_loop(self.variant, pair_loop_type(*self.rate_loop_args()))
        """The pair loop of that variant (``loop_compiler.compiled_pair_loop``), which the step loop calls."""
        self.controls = StepControls(
            verlet=option_id("integrator", config.integrator) == INTEGRATOR_VERLET,
            euler_interval=config.verlet_euler_interval,
            cfl=config.cfl,
            dt_floor=config.dt_floor,
            n_bodies=len(self.body_names),
            dt_factor=config.faults.dt_factor,
            motion_lag=config.faults.motion_lag,
            kick_factor=config.faults.kick_factor,
            shift=ShiftParams(
                kind=option_id("shifting", config.shifting),
                coefficient=config.shifting_coefficient,
                max_fraction=config.shifting_max_fraction,
                dx=config.dx,
                kernel_id=self.prm.kernel_id,
                h=config.h,
                dim=config.dim,
            ),
            source=source_params(config),
        )

    def advance(self, t: float, t_target: float, step: int, dt_log: np.ndarray) -> tuple:
        """``integrators.advance`` of this system from t towards t_target (its return tuple)."""
        return advance(
            self.fields,
            self.tags,
            self.grid,
            self.buffers,
            self.prm,
            self.controls,
            self.motion,
            t,
            t_target,
            step,
            dt_log,
            self.crossed,
            self.faces,
            self.pair_loop,
        )

    @staticmethod
    def variant_of(setup: Setup, config: SolverConfig) -> LoopVariant:
        """The pair-loop variant of a run of ``setup`` with ``config`` (``reference_solver.variant``)."""
        adami = option_id("boundary", config.boundary) == BOUNDARY_ADAMI
        thin = adami and not config.faults.two_sided_bodies and len(setup.bodies) > 0
        return loop_variant(scheme_params(config), config.faults, config.periodic, thin)

    def rate_loop_args(
        self, prm: SchemeParams | None = None, v_row: int = F_VX, rho_row: int = F_RHO
    ) -> tuple:
        """The arguments ``scheme.evaluate_rates`` gives the pair loop at the velocity and density rows
        ``v_row`` (x; y the next) and ``rho_row``, with the constants ``prm`` (default: the run's)."""
        f, tags, b = self.fields, self.tags, self.buffers
        return (
            f[F_X], f[F_Y], f[v_row], f[v_row + 1], f[rho_row], f[F_P_RHO2], f[F_MASS], f[F_WVX], f[F_WVY],
            tags[T_KIND], f[F_L11 : F_L22 + 1], f[F_X_SORT], f[F_Y_SORT], b.cell_start, b.stripes,
            b.n_stripes[0], b.n_stripes[2] == 1, b.pair_j, b.n_pairs, self.grid, prm or self.prm, f[F_AX],
            f[F_AY], f[F_DRHO], tags[T_BODY], self.faces,
        )  # fmt: skip

    def pair_loop_for(self, prm: SchemeParams) -> PairLoop:
        """The pair loop of this system's variant with the terms of the constants ``prm`` (the bench's
        profile switches terms off: ``validation.studies.bench_profile.rate_loop_terms``)."""
        variant = loop_variant(prm, self.variant.faults, self.periodic, self.variant.thin)
        return compiled_pair_loop(variant, pair_loop_type(*self.rate_loop_args(prm)))


def scheme_params(config: SolverConfig) -> SchemeParams:
    """The scheme's constants of a run: the config's named options as ids."""
    return SchemeParams(
        kernel_id=option_id("kernel", config.kernel),
        h=config.h,
        dim=config.dim,
        rho0=config.rho0,
        c0=config.c0,
        eos_id=option_id("eos", config.eos),
        eos_p1=config.eos_p1,
        eos_p2=config.eos_p2,
        gx=config.gravity[0],
        gy=config.gravity[1],
        fx=config.body_force[0],
        fy=config.body_force[1],
        alpha=config.alpha,
        beta=config.beta,
        nu=config.viscosity,
        delta_id=option_id("delta_sph", config.delta_sph),
        delta=config.delta_coefficient,
        boundary_id=option_id("boundary", config.boundary),
        slip_id=option_id("wall_slip", config.wall_slip),
        correction_id=option_id("kernel_correction", config.kernel_correction),
        viscous_id=option_id("viscous_term", config.viscous_term),
        wall_hydrostatic=config.faults.wall_hydrostatic,
        wall_mass_rho0=config.faults.wall_mass_rho0,
        free_slip_unmirrored=config.faults.free_slip_unmirrored,
        kernel_factor=config.faults.kernel_factor,
        body_p_rho2_floor=0.0,
    )


def source_params(config: SolverConfig) -> SourceParams:
    """The manufactured solution of a run as the step loop receives it (``sources.NO_SOURCE``: none)."""
    m = config.manufactured
    if m is None:
        return NO_SOURCE
    return SourceParams(
        kind=SOURCE_IDS[m.name],
        velocity=m.velocity,
        wavenumber=2.0 * math.pi / m.length,
        height=m.height,
        pressure=m.pressure,
        background=m.background,
        rho0=m.rho0,
        c0=m.c0,
        eos_id=option_id("eos", m.eos),
        eos_p1=m.eos_p1,
        eos_p2=m.eos_p2,
        nu=m.viscosity,
    )


def _check_periodic_walls(
    fields: np.ndarray, tags: np.ndarray, domain: tuple[float, ...], periodic: tuple[bool, bool]
) -> None:
    """ValueError naming ``domain`` when a wall or body particle lies outside the box in a periodic
    direction (they are never wrapped, and the cells of a periodic grid tile only the box)."""
    solid = tags[T_KIND] != FLUID
    for axis, (row, low, high) in enumerate(((F_X, domain[0], domain[1]), (F_Y, domain[2], domain[3]))):
        values = fields[row][solid]
        if periodic[axis] and values.size and (values.min() < low or values.max() >= high):
            raise ValueError(
                f"domain: wall and body particles must lie inside the periodic range [{low:g}, {high:g}) "
                f"of {'xy'[axis]}"
            )


def _set_given_density(fields: np.ndarray, rho: np.ndarray, config: SolverConfig) -> None:
    """Start the fluid (the first ``rho.size`` columns, before any sort) at the given densities, with masses
    rho dx^dim so that every particle's volume is dx^dim (``FluidParticles.rho``)."""
    fluid = slice(0, rho.size)
    fields[F_RHO, fluid] = rho
    fields[F_AUX_RHO, fluid] = rho
    fields[F_MASS, fluid] = rho * config.dx**config.dim


def _motion_tables(
    bodies: tuple[MovingBody, ...],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return pack_tables(
        [b.motion_t for b in bodies],
        [b.motion_dx for b in bodies],
        [b.motion_dy for b in bodies],
        [b.smoothing_time for b in bodies],
    )


def _output_times(config: SolverConfig) -> np.ndarray:
    """Output times: multiples of output_dt up to t_end, t_end itself and the snapshot times."""
    n = int(math.floor(config.t_end / config.output_dt + 1e-9))
    times = np.concatenate(
        [
            np.arange(n + 1) * config.output_dt,
            [config.t_end],
            [t for t in config.snapshot_times if 0.0 <= t <= config.t_end],
        ]
    )
    times = np.unique(times)
    keep = np.concatenate([[True], np.diff(times) > 1e-9 * max(config.t_end, 1.0)])
    return times[keep]


def rates_at_start(system: System) -> None:
    """Place the bodies at t = 0 and evaluate the rates of the initial state (with a manufactured
    solution's source terms at t = 0, ``sources.add_source_rates``)."""
    advance_bodies_to(system, 0.0)
    evaluate_rates(
        system.fields,
        system.tags,
        system.grid,
        system.buffers,
        system.prm,
        F_VX,
        F_RHO,
        system.faces,
        system.pair_loop,
    )
    if system.controls.source.kind != NO_SOURCE.kind:
        add_source_rates(system.fields, system.tags[T_KIND], 0.0, system.controls.source)


def advance_bodies_to(system: System, t: float) -> None:
    """Put the body particles on their paths at time t (positions, velocities, accelerations), late by the
    planted ``motion_lag`` (0 in the correct solver), and their core lines into the thin-body arrays."""
    if not system.body_names:
        return
    table, n_rows, window, box0 = system.motion
    state = np.zeros((table.shape[0], 6))
    body_state(table, n_rows, window, float(t) - system.controls.motion_lag, state)
    set_body_kinematics(system.fields, system.tags, state)
    boxes = np.zeros_like(box0)
    body_boxes(box0, state, boxes)
    set_body_lines(boxes, state, system.faces.lines)


def warm_up(config: SolverConfig, variant: LoopVariant | None = None) -> float:
    """Compile (or load from cache) the numba code on a tiny system; returns the time taken [s]. The tiny
    system is not periodic and has one moving body, but it is given the run's pair-loop ``variant``
    (``System.variant``), so that the loop the run calls is compiled: a periodic variant on a grid without
    periods measures plain differences, a variant without thin bodies treats the body as a wall."""
    start = time.perf_counter()
    config = replace(config, periodic=(False, False))
    dx = config.dx
    fluid = FluidParticles(np.array([0.5, 1.5, 0.5, 1.5]) * dx, np.array([0.5, 0.5, 1.5, 1.5]) * dx)
    walls = WallParticles(np.array([0.5, 1.5]) * dx, np.array([-0.5, -0.5]) * dx)
    body = MovingBody(
        "warm-up",
        np.array([3.0]) * dx,
        np.array([1.0]) * dx,
        np.array([0.0, 1.0]),
        np.array([0.0, 0.0]),
        np.array([0.0, dx]),
        dx,
    )
    system = System(Setup(fluid, walls, (body,)), config, variant)
    rates_at_start(system)
    system.advance(0.0, 1e-9, 0, np.empty(8))
    sampler = ProbeSampler(
        Probes(gauge_names=("g",), gauge_x=(dx,), point_names=("p",), point_x=(dx,), point_y=(dx,)),
        system.fields,
        system.tags,
        dx,
        config.h,
        config.support_radius,
        system.prm.kernel_id,
        config.dim,
        config.gravity,
    )
    sampler.sample(system.fields, system.tags)
    return time.perf_counter() - start


def _snapshot(system: System) -> tuple[np.ndarray, ...]:
    """Particle state in the original order: x, y, vx, vy, rho, p."""
    ids = system.tags[T_ID]
    out = []
    for row in (F_X, F_Y, F_VX, F_VY, F_RHO, F_P):
        values = np.empty(ids.size)
        values[ids] = system.fields[row]
        out.append(values)
    return tuple(out)


def run(
    setup: Setup,
    config: SolverConfig,
    probes: Probes | None = None,
    progress: Callable[[float, float, int], None] | None = None,
    checkpoints: Checkpoints | None = None,
    resume: dict[str, np.ndarray] | None = None,
) -> RunResult:
    """Run a simulation and return its time series, snapshots and stop reason.

    Parameters
    ----------
    setup : Setup
        Fluid, wall and body particles at t = 0.
    config : SolverConfig
        Method, constants and stopping rules.
    probes : Probes, optional
        What to sample at every output time besides energies and mass.
    progress : callable, optional
        Called as ``progress(t, t_end, n_steps)`` at every output time.
    checkpoints : Checkpoints, optional
        When to hand the run's state to a callback (``run_state``); none by default.
    resume : dict, optional
        A state taken by ``checkpoints`` from a run of the same setup and config: the run continues from
        it (``run_state.StateMismatch`` when it does not fit). ``wall_time_s`` then counts both parts.

    Returns
    -------
    RunResult
        The records up to the last good output time; ``stop_reason`` is ``"t_end"``, ``"steady_state"`` or
        the sentence of the check that failed.
    """
    probes = probes or Probes()
    if config.n_threads is not None:
        numba.set_num_threads(int(config.n_threads))
    compile_time = warm_up(config, System.variant_of(setup, config))
    wall_start = time.perf_counter()
    system = System(setup, config)
    rates_at_start(system)
    sampler = ProbeSampler(
        probes,
        system.fields,
        system.tags,
        config.dx,
        config.h,
        config.support_radius,
        system.prm.kernel_id,
        config.dim,
        config.gravity,
    )
    targets = _output_times(config)
    snapshot_times = set(np.round(config.snapshot_times, 12).tolist())
    steady = (
        SteadyState(config.steady_ke_fraction, config.steady_window)
        if config.steady_ke_fraction is not None
        else None
    )
    log = RunLog(targets=targets, steady=steady)
    dt_log = np.empty(DT_LOG_CHUNK)
    t = 0.0
    step = 0
    first = 0
    wall_before = 0.0
    if resume is not None:
        t, step, first, wall_before = restore(
            resume, system.fields, system.tags, system.buffers, system.faces, sampler, log
        )
    last_save = time.perf_counter()
    stop_reason = "t_end"
    kind = system.tags[T_KIND]
    for k in range(first, targets.size):
        target = targets[k]
        if k > 0:
            status = STATUS_LOG_FULL
            while status == STATUS_LOG_FULL:
                status, t, step, n_logged, particle, body, dt = system.advance(t, float(target), step, dt_log)
                log.dt_logs.append(dt_log[:n_logged].copy())
            if status == STATUS_NOT_FINITE:
                name = non_finite_field(system.fields, system.tags) or "acceleration"
                stop_reason = f"NaN in {name} at t={t:.6g} s, step {step}"
                break
            if status == STATUS_DT_FLOOR:
                stop_reason = dt_floor_reason(dt, config.dt_floor, t, step)
                break
            if status == STATUS_CROSSED:
                stop_reason = crossing_reason(particle, system.body_names[body], t, step)
                break
        equation_of_state(kind, system.fields[F_RHO], system.fields[F_P], system.fields[F_P_RHO2], system.prm)
        reason = check_state(
            system.fields,
            system.tags,
            t,
            step,
            config.rho0,
            config.density_band,
            config.density_band_fraction,
            system.domain,
            config.periodic,
        )
        if reason is not None:
            stop_reason = reason
            break
        log.times.append(float(target))
        log.records.append(sampler.sample(system.fields, system.tags))
        if round(float(target), 12) in snapshot_times:
            log.snaps.append(_snapshot(system))
            log.snap_times.append(float(target))
        if progress is not None:
            progress(float(target), config.t_end, step)
        if steady is not None and steady.update(float(target), float(log.records[-1]["kinetic_energy"])):
            stop_reason = "steady_state"
            break
        if (
            checkpoints is not None
            and k + 1 < targets.size
            and time.perf_counter() - last_save >= checkpoints.every_s
        ):
            wall = wall_before + time.perf_counter() - wall_start
            checkpoints.save(
                capture(
                    system.fields,
                    system.tags,
                    system.buffers,
                    system.faces,
                    sampler,
                    log,
                    t=t,
                    step=step,
                    next_output=k + 1,
                    wall_time_s=wall,
                )
            )
            last_save = time.perf_counter()
    wall_time = wall_before + time.perf_counter() - wall_start
    return _result(system, config, probes, log, stop_reason, step, wall_time, compile_time)


def _result(
    system: System,
    config: SolverConfig,
    probes: Probes,
    log: RunLog,
    stop_reason: str,
    n_steps: int,
    wall_time: float,
    compile_time: float,
) -> RunResult:
    """Stack the per-output records into arrays and assemble the result."""
    times, records, snaps, snap_times = log.times, log.records, log.snaps, log.snap_times
    series: dict[str, np.ndarray] = {}
    if records:
        for name in records[0]:
            series[name] = np.array([r[name] for r in records], dtype=np.float64)
    n = system.fields.shape[1]
    kind = np.empty(n, dtype=np.int64)
    kind[system.tags[T_ID]] = system.tags[T_KIND]
    stacked = [np.array([s[c] for s in snaps]).reshape(len(snaps), n) for c in range(6)]
    snapshots = Snapshots(np.asarray(snap_times, dtype=np.float64), *stacked, kind=kind)
    dts = np.concatenate(log.dt_logs) if log.dt_logs else np.empty(0)
    dt_stats = (float(dts.min()), float(np.median(dts)), float(dts.max())) if dts.size else (0.0,) * 3
    return RunResult(
        time=np.asarray(times, dtype=np.float64),
        series=series,
        snapshots=snapshots,
        stop_reason=stop_reason,
        n_steps=n_steps,
        wall_time_s=wall_time,
        compile_time_s=compile_time,
        dt_min=dt_stats[0],
        dt_median=dt_stats[1],
        dt_max=dt_stats[2],
        n_particles=n,
        n_fluid=system.n_fluid,
        dx=config.dx,
        h=config.h,
        c0=config.c0,
        probes=probes,
        body_names=tuple(system.body_names),
    )
