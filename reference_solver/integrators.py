"""Time integration: the step loops, compiled, advancing the particles between two output times.

Both integrators evaluate the rates once per step (``scheme.evaluate_rates``), take the adaptive step
dt = min(cfl h / (c0 + |v|max), 0.25 sqrt(h / |a|max), 0.125 h^2 / nu) (``equations.stable_time_step``, with
nu the viscous term's stiffest diffusivity, ``params.diffusive_viscosity``: 3 nu for Monaghan's radial form),
clipped so that a step ends exactly on the next output time (the last two steps before it share the
remaining time when it is less than two steps, so that no step is tiny), and stop early (returning a status
code, never raising) when dt is not finite, falls below the floor, or a fluid particle crosses a moving body.
With a manufactured solution (``StepControls.source``) each evaluation is followed by its source terms at the
evaluation's time t + dt (``sources.add_source_rates``).

``"symplectic"``: kick-drift-kick leapfrog (velocity Verlet; Verlet 1967, Swope et al. 1982, J. Chem. Phys.
76, 637), second order, time-reversible for position-dependent forces, with ONE evaluation per step:

    v^{n+1/2} = v^n + dt/2 a^n,      rho^{n+1/2} = rho^n + dt/2 (d rho/dt)^n              (kick)
    x^{n+1}   = x^n + dt v^{n+1/2}                                                        (drift)
    a^{n+1}, (d rho/dt)^{n+1} = rates(x^{n+1}, v*, rho*),  v* = v^n + dt a^n, rho* = rho^n + dt (d rho/dt)^n
    v^{n+1}   = v^{n+1/2} + dt/2 a^{n+1},   rho^{n+1} = rho^{n+1/2} + dt/2 (d rho/dt)^{n+1}   (kick)

The rates at the end of a step are those at the start of the next (the force at the half step is reused). The
pressure and viscous terms depend on density and velocity, which are only known at the half step when the
forces are needed; they are evaluated at the first-order predictions v*, rho*, so that the endpoint rates
are accurate to O(dt^2) and the trapezoidal kicks keep the scheme second order.

``"verlet"``: the Verlet scheme of Monaghan (1989, J. Comput. Phys. 82, 1) as used in SPH codes (Crespo et
al. 2015, Comput. Phys. Commun. 187, 204, eqs. 28-30):

    x^{n+1} = x^n + dt v^n + dt^2/2 a^n,   v^{n+1} = v^{n-1} + 2 dt a^n,
    rho^{n+1} = rho^{n-1} + 2 dt (d rho/dt)^n

with, every ``verlet_euler_interval`` steps (and at the first), the Euler step v^{n+1} = v^n + dt a^n,
rho^{n+1} = rho^n + dt (d rho/dt)^n, which keeps the even and odd sequences from decoupling. The ``F_AUX_*``
rows hold v^{n-1}, rho^{n-1}.

In a periodic box (``SolverConfig.periodic``) every fluid particle that drifted out through one side is put
back through the other after each drift (``wrap_positions``), before the rates are evaluated; walls and
bodies are never wrapped. With ``SolverConfig.shifting`` on, the fluid particles are then shifted towards a
uniform distribution (``reference_solver.shifting``), positions only, before the rates are evaluated.

The step's streaming loops (the speed limit, the kick-drift, the final kick, and the sort's drift check) run
serially below ``neighbours.STREAMING_SERIAL_BELOW`` particles, where waking a second thread costs more than
it saves, and in parallel above; the step's other loops always use every numba thread.

Dynamic-boundary wall particles integrate their density the same way, clamped below at rho0 so that walls
never attract fluid (Crespo et al. 2007; Crespo et al. 2015, sec. 2.4). Body particles are placed at every
step on their smoothed table path (``reference_solver.motion``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .equations import stable_time_step
from .layout import (
    F_AUX_RHO,
    F_AUX_VX,
    F_AUX_VY,
    F_AX,
    F_AY,
    F_DRHO,
    F_RHO,
    F_VX,
    F_VY,
    F_X,
    F_X0,
    F_Y,
    F_Y0,
    FLUID,
    T_BODY,
    T_ID,
    T_KIND,
)
from .motion import body_state
from .neighbours import STREAMING_SERIAL_BELOW, Grid, periodic_coordinate
from .options import BOUNDARY_DYNAMIC, SHIFT_NONE
from .pair_lists import SortBuffers, sort_particles
from .params import SchemeParams, diffusive_viscosity
from .scheme import evaluate_rates
from .shifting import ShiftParams, shift_positions
from .sources import SOURCE_NONE, SourceParams, add_source_rates
from .thin_bodies import FaceStates, segment_hits_box, set_body_lines


class StepControls(NamedTuple):
    """How the step loop steps and when it gives up (see ``SolverConfig``)."""

    verlet: bool
    """True for the Verlet integrator, False for kick-drift-kick."""
    euler_interval: int
    """Verlet only: an Euler step every this many steps."""
    cfl: float
    """Courant number of the acoustic condition."""
    dt_floor: float
    """The loop stops when the time step falls below this value [s]."""
    n_bodies: int
    """Number of moving bodies."""
    dt_factor: float
    """Planted fault (``config.Faults``): factor on the stable time step, 1 in the correct solver."""
    motion_lag: float
    """Planted fault: delay of the bodies' prescribed motion [s], 0 in the correct solver."""
    kick_factor: float
    """Planted fault: factor on the time step of the final half kick (kick-drift-kick), 1 in the correct
    solver, 0 for a lost half kick."""
    shift: ShiftParams
    """Particle shifting after each position update (``reference_solver.shifting``); kind 0: off."""
    source: SourceParams
    """The manufactured solution whose source terms each rate evaluation adds, at the evaluation's time
    (``reference_solver.sources``); kind 0: none."""


STATUS_REACHED = 0
STATUS_LOG_FULL = 1
STATUS_NOT_FINITE = 2
STATUS_DT_FLOOR = 3
STATUS_CROSSED = 4
"""Return codes of the step loops: reached the target time; dt log full (call again); dt not finite; dt below
the floor; a fluid particle crossed a moving body."""


@njit(cache=True, parallel=True)
def _max_speed_and_acceleration_team(fields: np.ndarray, kind: np.ndarray) -> tuple[float, float, int]:
    v2_max = 0.0
    a2_max = 0.0
    n_bad = 0
    for i in prange(kind.size):
        if kind[i] == FLUID:
            v2 = fields[F_VX, i] * fields[F_VX, i] + fields[F_VY, i] * fields[F_VY, i]
            a2 = fields[F_AX, i] * fields[F_AX, i] + fields[F_AY, i] * fields[F_AY, i]
            if math.isfinite(v2) and math.isfinite(a2):
                v2_max = max(v2_max, v2)
                a2_max = max(a2_max, a2)
            else:
                n_bad += 1
    return v2_max, a2_max, n_bad


@njit(cache=True)
def _max_speed_and_acceleration_one(fields: np.ndarray, kind: np.ndarray) -> tuple[float, float, int]:
    v2_max = 0.0
    a2_max = 0.0
    for i in range(kind.size):
        if kind[i] == FLUID:
            v2 = fields[F_VX, i] * fields[F_VX, i] + fields[F_VY, i] * fields[F_VY, i]
            a2 = fields[F_AX, i] * fields[F_AX, i] + fields[F_AY, i] * fields[F_AY, i]
            if not (math.isfinite(v2) and math.isfinite(a2)):
                return v2_max, a2_max, 1
            v2_max = max(v2_max, v2)
            a2_max = max(a2_max, a2)
    return v2_max, a2_max, 0


@njit(cache=True)
def max_speed_and_acceleration(fields: np.ndarray, kind: np.ndarray) -> tuple[float, float]:
    """Largest |v| [m/s] and |a| [m/s^2] over the fluid; NaN for both if any of them is not finite.

    Serial below ``neighbours.STREAMING_SERIAL_BELOW`` particles, a parallel team above (module docstring).
    """
    if kind.size < STREAMING_SERIAL_BELOW:
        v2_max, a2_max, n_bad = _max_speed_and_acceleration_one(fields, kind)
    else:
        v2_max, a2_max, n_bad = _max_speed_and_acceleration_team(fields, kind)
    if n_bad > 0:
        return math.nan, math.nan
    return math.sqrt(v2_max), math.sqrt(a2_max)


@njit(cache=True, parallel=True)
def set_body_kinematics(fields: np.ndarray, tags: np.ndarray, state: np.ndarray) -> None:
    """Place every body particle on its body's path: x = x0 + X(t), v = V(t), a = A(t) (``state`` rows)."""
    body = tags[T_BODY]
    for i in prange(body.size):
        b = body[i]
        if b < 0:
            continue
        fields[F_X, i] = fields[F_X0, i] + state[b, 0]
        fields[F_Y, i] = fields[F_Y0, i] + state[b, 1]
        fields[F_VX, i] = state[b, 2]
        fields[F_VY, i] = state[b, 3]
        fields[F_AUX_VX, i] = state[b, 2]
        fields[F_AUX_VY, i] = state[b, 3]
        fields[F_AX, i] = state[b, 4]
        fields[F_AY, i] = state[b, 5]


@njit(cache=True, parallel=True)
def count_body_crossings(
    fields: np.ndarray,
    kind: np.ndarray,
    boxes: np.ndarray,
    dt: float,
    half_acceleration: bool,
    crossed: np.ndarray,
) -> int:
    """Flag the fluid particles whose last displacement crossed the core line of a moving body.

    The displacement of the step just taken is dt v (kick-drift-kick, v the half-step velocity in ``F_VX``)
    or, with ``half_acceleration``, dt v^{n} + dt^2 / 2 a (Verlet; v^n is then in ``F_AUX_VX``).
    ``boxes[b]`` = (x_min, x_max, y_min, y_max) is body b's core line at the end of the step (a degenerate
    box, see ``reference_solver.runner.body_core_line``): the mid-line of its particle centres along its
    longer side, e.g. the vertical mid-plane of a gate. A fluid particle that crosses it has gone at least
    halfway through the body; one that only grazes a face or a corner (which happens at sharp moving
    corners) is not flagged. ``crossed[i]`` receives the body index, or -1. Returns the number flagged.
    """
    x = fields[F_X]
    y = fields[F_Y]
    if half_acceleration:
        ux = fields[F_AUX_VX]
        uy = fields[F_AUX_VY]
        c_a = 0.5 * dt * dt
    else:
        ux = fields[F_VX]
        uy = fields[F_VY]
        c_a = 0.0
    ax = fields[F_AX]
    ay = fields[F_AY]
    n_crossed = 0
    for i in prange(x.size):
        crossed[i] = -1
        if kind[i] != FLUID:
            continue
        x_old = x[i] - dt * ux[i] - c_a * ax[i]
        y_old = y[i] - dt * uy[i] - c_a * ay[i]
        for b in range(boxes.shape[0]):
            if segment_hits_box(x_old, y_old, x[i], y[i], boxes[b, 0], boxes[b, 1], boxes[b, 2], boxes[b, 3]):
                crossed[i] = b
                n_crossed += 1
                break
    return n_crossed


@njit(cache=True)
def first_crossing(crossed: np.ndarray, ids: np.ndarray) -> tuple[int, int]:
    """(original id, body index) of the flagged particle with the smallest original id."""
    best_id = -1
    best_body = -1
    for i in range(crossed.size):
        if crossed[i] >= 0 and (best_id < 0 or ids[i] < best_id):
            best_id = ids[i]
            best_body = crossed[i]
    return best_id, best_body


@njit(cache=True, inline="always")
def _kick_drift_particle(fields: np.ndarray, kind: np.ndarray, i: int, dt: float, dynamic: bool,
                         rho0: float) -> None:  # fmt: skip
    half = 0.5 * dt
    fluid = kind[i] == FLUID
    rho_i = fields[F_RHO, i]
    drho_i = fields[F_DRHO, i]
    if fluid:
        vx_i = fields[F_VX, i]
        vy_i = fields[F_VY, i]
        ax_i = fields[F_AX, i]
        ay_i = fields[F_AY, i]
        x_i = fields[F_X, i]
        y_i = fields[F_Y, i]
        vx_half = vx_i + half * ax_i
        vy_half = vy_i + half * ay_i
        fields[F_VX, i] = vx_half
        fields[F_VY, i] = vy_half
        fields[F_AUX_VX, i] = vx_half + half * ax_i
        fields[F_AUX_VY, i] = vy_half + half * ay_i
        fields[F_X, i] = x_i + dt * vx_half
        fields[F_Y, i] = y_i + dt * vy_half
    if fluid or dynamic:
        rho_half = rho_i + half * drho_i
        rho_pred = rho_half + half * drho_i
        if not fluid:
            rho_half = max(rho_half, rho0)
            rho_pred = max(rho_pred, rho0)
        fields[F_RHO, i] = rho_half
        fields[F_AUX_RHO, i] = rho_pred


@njit(cache=True, parallel=True)
def _kick_drift_team(fields: np.ndarray, kind: np.ndarray, dt: float, dynamic: bool, rho0: float) -> None:
    for i in prange(kind.size):
        _kick_drift_particle(fields, kind, i, dt, dynamic, rho0)


@njit(cache=True)
def _kick_drift_one(fields: np.ndarray, kind: np.ndarray, dt: float, dynamic: bool, rho0: float) -> None:
    for i in range(kind.size):
        _kick_drift_particle(fields, kind, i, dt, dynamic, rho0)


@njit(cache=True)
def kick_drift(fields: np.ndarray, kind: np.ndarray, dt: float, dynamic: bool, rho0: float) -> None:
    """First half of a kick-drift-kick step: half kick, drift, and the predictions v*, rho* for the rates.
    Serial below ``neighbours.STREAMING_SERIAL_BELOW`` particles (module docstring).

    A particle's update (``_kick_drift_particle``) loads every value it reads before its first store. With
    the loads between the stores, as in ``fields[F_X, i] += dt * v``, the serial driver took about 27 ns per
    particle, some 20 times the final kick: on the bench profile's mid-step state
    (``validation.studies.bench_profile.prepare_state``, 23,429 particles), one thread, the median of 200
    calls of each form in one process, 0.62 ms against 0.040 ms. The arithmetic is the same, so the results
    are the same to the bit (``tests/solver/test_streaming_loops.py``, ``tests/solver/loop_harness.py``)."""
    if kind.size < STREAMING_SERIAL_BELOW:
        _kick_drift_one(fields, kind, dt, dynamic, rho0)
    else:
        _kick_drift_team(fields, kind, dt, dynamic, rho0)


@njit(cache=True, inline="always")
def _final_kick_particle(fields: np.ndarray, kind: np.ndarray, i: int, dt: float, dynamic: bool,
                         rho0: float) -> None:  # fmt: skip
    half = 0.5 * dt
    if kind[i] == FLUID:
        fields[F_VX, i] += half * fields[F_AX, i]
        fields[F_VY, i] += half * fields[F_AY, i]
        fields[F_RHO, i] += half * fields[F_DRHO, i]
    elif dynamic:
        fields[F_RHO, i] = max(fields[F_RHO, i] + half * fields[F_DRHO, i], rho0)
    else:
        fields[F_RHO, i] = fields[F_AUX_RHO, i]


@njit(cache=True, parallel=True)
def _final_kick_team(fields: np.ndarray, kind: np.ndarray, dt: float, dynamic: bool, rho0: float) -> None:
    for i in prange(kind.size):
        _final_kick_particle(fields, kind, i, dt, dynamic, rho0)


@njit(cache=True)
def _final_kick_one(fields: np.ndarray, kind: np.ndarray, dt: float, dynamic: bool, rho0: float) -> None:
    for i in range(kind.size):
        _final_kick_particle(fields, kind, i, dt, dynamic, rho0)


@njit(cache=True)
def final_kick(fields: np.ndarray, kind: np.ndarray, dt: float, dynamic: bool, rho0: float) -> None:
    """Second half kick of a kick-drift-kick step, with the rates just evaluated at the step's end.
    Serial below ``neighbours.STREAMING_SERIAL_BELOW`` particles (module docstring)."""
    if kind.size < STREAMING_SERIAL_BELOW:
        _final_kick_one(fields, kind, dt, dynamic, rho0)
    else:
        _final_kick_team(fields, kind, dt, dynamic, rho0)


@njit(cache=True, parallel=True)
def verlet_update(
    fields: np.ndarray, kind: np.ndarray, dt: float, euler: bool, dynamic: bool, rho0: float
) -> None:
    """One Verlet (or, with ``euler``, Euler) update of position, velocity and density (module docstring)."""
    half_dt2 = 0.5 * dt * dt
    for i in prange(kind.size):
        fluid_i = kind[i] == FLUID
        if not (fluid_i or dynamic):
            continue
        drho = fields[F_DRHO, i]
        rho_new = fields[F_RHO, i] + dt * drho if euler else fields[F_AUX_RHO, i] + 2.0 * dt * drho
        fields[F_AUX_RHO, i] = fields[F_RHO, i]
        fields[F_RHO, i] = rho_new if fluid_i else max(rho_new, rho0)
        if not fluid_i:
            continue
        ax = fields[F_AX, i]
        ay = fields[F_AY, i]
        vx = fields[F_VX, i]
        vy = fields[F_VY, i]
        fields[F_X, i] += dt * vx + half_dt2 * ax
        fields[F_Y, i] += dt * vy + half_dt2 * ay
        if euler:
            vx_new = vx + dt * ax
            vy_new = vy + dt * ay
        else:
            vx_new = fields[F_AUX_VX, i] + 2.0 * dt * ax
            vy_new = fields[F_AUX_VY, i] + 2.0 * dt * ay
        fields[F_AUX_VX, i] = vx
        fields[F_AUX_VY, i] = vy
        fields[F_VX, i] = vx_new
        fields[F_VY, i] = vy_new


@njit(cache=True, parallel=True)
def wrap_positions(fields: np.ndarray, kind: np.ndarray, grid: Grid) -> None:
    """Move every fluid particle that left a periodic box through one side back in through the other:
    x <- x_min + (x - x_min) mod L_x, likewise in y (``neighbours.periodic_coordinate``)."""
    for i in prange(kind.size):
        if kind[i] == FLUID:
            fields[F_X, i] = periodic_coordinate(fields[F_X, i], grid.x_min, grid.period_x)
            fields[F_Y, i] = periodic_coordinate(fields[F_Y, i], grid.y_min, grid.period_y)


@njit(cache=True)
def body_boxes(box0: np.ndarray, state: np.ndarray, boxes: np.ndarray) -> None:
    """The bodies' core lines (degenerate boxes) box0, at zero displacement, shifted by X(t) in ``state``."""
    for b in range(box0.shape[0]):
        boxes[b, 0] = box0[b, 0] + state[b, 0]
        boxes[b, 1] = box0[b, 1] + state[b, 0]
        boxes[b, 2] = box0[b, 2] + state[b, 1]
        boxes[b, 3] = box0[b, 3] + state[b, 1]


@njit(cache=True)
def advance(
    fields: np.ndarray,
    tags: np.ndarray,
    grid: Grid,
    buffers: SortBuffers,
    prm: SchemeParams,
    controls: StepControls,
    motion: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    t: float,
    t_target: float,
    step: int,
    dt_log: np.ndarray,
    crossed: np.ndarray,
    faces: FaceStates,
    pair_loop: Callable[..., None],
) -> tuple[int, float, int, int, int, int, float]:
    """Advance from t towards t_target, one evaluation of the rates per step.

    The rates in ``fields`` must be those of the current state on entry (the runner evaluates them once at
    t = 0); they are again on return. ``controls`` says how to step and when to give up; ``motion`` is
    (table, n_rows, window, box0) of the moving bodies (``reference_solver.motion.pack_tables``; box0 (n, 4)
    the boxes at zero displacement); ``faces`` the thin-body work arrays (``reference_solver.thin_bodies``),
    whose body lines are updated at every step; ``pair_loop`` the run's compiled pair loop
    (``scheme.evaluate_rates``).

    Returns
    -------
    tuple
        (status, t, step, n_logged, particle, body, dt): a ``STATUS_*`` code, the time and step count
        reached, how many step sizes were written into ``dt_log``, and for ``STATUS_CROSSED`` the original
        id of the crossing particle and the body's index; ``dt`` the last step size tried.
    """
    table, n_rows, window, box0 = motion
    verlet = controls.verlet
    n_bodies = controls.n_bodies
    kind = tags[T_KIND]
    dynamic = prm.boundary_id == BOUNDARY_DYNAMIC
    periodic = grid.period_x > 0.0 or grid.period_y > 0.0
    state = np.zeros((max(n_bodies, 1), 6))
    boxes = np.zeros((max(n_bodies, 1), 4))
    shifting = controls.shift.kind != SHIFT_NONE
    shift_work = np.empty((2, kind.size if shifting else 0))
    forced = controls.source.kind != SOURCE_NONE
    v_max, a_max = max_speed_and_acceleration(fields, kind)
    n_logged = 0
    dt = 0.0
    while True:
        nu_dt = diffusive_viscosity(prm.nu, prm.viscous_id)
        dt = stable_time_step(prm.h, prm.c0, v_max, a_max, nu_dt, controls.cfl) * controls.dt_factor
        if not math.isfinite(dt):
            return STATUS_NOT_FINITE, t, step, n_logged, -1, -1, dt
        if dt < controls.dt_floor:
            return STATUS_DT_FLOOR, t, step, n_logged, -1, -1, dt
        remaining = t_target - t
        last = remaining <= dt
        if last:
            dt = remaining
        elif remaining < 2.0 * dt:
            dt = 0.5 * remaining
        if verlet:
            verlet_update(fields, kind, dt, step % controls.euler_interval == 0, dynamic, prm.rho0)
        else:
            kick_drift(fields, kind, dt, dynamic, prm.rho0)
        if n_bodies > 0:
            body_state(table, n_rows, window, t + dt - controls.motion_lag, state)
            body_boxes(box0, state, boxes)
            set_body_lines(boxes, state, faces.lines)
            set_body_kinematics(fields, tags, state)
            if count_body_crossings(fields, kind, boxes, dt, verlet, crossed) > 0:
                particle, body = first_crossing(crossed, tags[T_ID])
                return STATUS_CROSSED, t + dt, step + 1, n_logged, particle, body, dt
        if periodic:
            wrap_positions(fields, kind, grid)
        if shifting:
            sort_particles(fields, tags, grid, buffers)
            shift_positions(fields, kind, buffers.cell_start, grid, controls.shift, dt, v_max, shift_work)
        if verlet:
            evaluate_rates(fields, tags, grid, buffers, prm, F_VX, F_RHO, faces, pair_loop)
            if forced:
                add_source_rates(fields, kind, t + dt, controls.source)
        else:
            evaluate_rates(fields, tags, grid, buffers, prm, F_AUX_VX, F_AUX_RHO, faces, pair_loop)
            if forced:
                add_source_rates(fields, kind, t + dt, controls.source)
            final_kick(fields, kind, dt * controls.kick_factor, dynamic, prm.rho0)
        v_max, a_max = max_speed_and_acceleration(fields, kind)
        t = t_target if last else t + dt
        step += 1
        dt_log[n_logged] = dt
        n_logged += 1
        if last:
            return STATUS_REACHED, t, step, n_logged, -1, -1, dt
        if n_logged == dt_log.size:
            return STATUS_LOG_FULL, t, step, n_logged, -1, -1, dt
