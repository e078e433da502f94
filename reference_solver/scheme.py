"""The WCSPH scheme: the ordered stages of one evaluation of the rates d v / dt and d rho / dt.

One evaluation, as the integrators call it, is

1. ``sort_particles``: when a particle has moved half the cell skin since the last sort, cell index of
   every particle, counting sort, reorder all particle arrays by cell (``reference_solver.neighbours``), so
   that neighbours are contiguous in memory, and list each particle's half-stencil neighbours within the
   support plus the skin (``build_pair_lists``);
2. ``equation_of_state``: p = p(rho) for the fluid (and for dynamic-boundary walls);
3. wall state: for ``"adami"`` walls, ``adami_wall_state`` extrapolates pressure, density and a no-slip or
   free-slip ghost velocity from the fluid onto every wall and body particle (Adami, Hu & Adams 2012); for
   ``"dynamic"`` walls (Crespo, Gomez-Gesteira & Dalrymple 2007) the wall particles keep their own,
   integrated density; then, with ``kernel_correction="bonet_lok"``, ``kernel_correction_matrices`` gives
   every fluid particle its correction matrix L_i (Bonet & Lok 1999);
   with Adami walls, moving bodies then get one state per face (``thin_body_states``; the thin-body
   condition of ``reference_solver.thin_bodies``, which also cuts fluid pairs across a body and continues a
   thin body's lattice behind each face, ``virtual_layers``);
4. ``compute_rates``: ONE pass over the pairs that sums, each pair once for both of its particles (the
   functions of ``reference_solver.equations``, in ``pair_rates``), the continuity equation, the symmetric
   pressure force, Monaghan's artificial viscosity, the optional laminar viscosity (Morris et al.'s
   Laplacian, or Monaghan's pairwise-radial form, ``SolverConfig.viscous_term``) and the optional
   delta-SPH density diffusion (the gradient terms with the pair's corrected gradient
   (L_i + L_j) / 2 grad W_ij when the correction is on), then adds gravity and the body force.

Particle data live in two 2D arrays whose rows are the fields (so that sorting is one gather): ``fields``
(float64, rows ``F_*``) and ``tags`` (int64, rows ``T_*``), laid out in ``reference_solver.layout``. Particle
kinds follow the results format: 0 fluid, 1 fixed wall, 2 moving body. Each loop over particles is parallel
(``prange``) and writes only the entries of its own particle i, so there are no races, except the pair loop,
which writes both particles of a pair and is made race-free by its column stripes (``compute_rates``).

Periodic boundaries (``SolverConfig.periodic``) live in the grid (``neighbours.Grid``): every stage reads
its neighbours through the wrapped stencils of ``neighbours.half_stencil`` / ``full_stencil_column`` and
measures r_ij as the minimum image, so the pair lists, the Adami wall state and the pair loop all see across
the seam; with the options off these are the clamped stencils and plain differences of before.

Walls and bodies enter the fluid's equations as neighbours j with the pressure p_j and density rho_j of their
boundary model. In the continuity equation their velocity is the prescribed wall velocity (zero for fixed
walls); in the viscous terms (artificial and laminar) it is ``F_WVX``, ``F_WVY``: the no-slip ghost velocity
2 v_w - <v_f> of Adami et al. (2012, eq. 23) or the free-slip one <v_f> (``SolverConfig.wall_slip``), or
the wall velocity itself for dynamic boundaries. Delta-SPH
diffusion acts between fluid particles only, so walls neither receive nor lose mass through it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .eos import density_from_pressure, pressure, sound_speed_squared
from .equations import (
    adami_wall_pressure,
    artificial_viscosity,
    continuity_rate,
    density_diffusion,
    hydrostatic_density_difference,
    laminar_viscosity_factor,
    monaghan_cleary_viscosity,
    pressure_factor,
)
from .kernels import kernel_dwdr, kernel_radius, kernel_w
from .layout import (
    F_AX,
    F_AY,
    F_DRHO,
    F_L11,
    F_L22,
    F_MASS,
    F_P,
    F_P_RHO2,
    F_VOLUME,
    F_WVX,
    F_WVY,
    F_X,
    F_X_SORT,
    F_Y,
    F_Y_SORT,
    FLUID,
    N_FIELDS,
    N_TAGS,
    T_BODY,
    T_KIND,
    WALL,
)
from .neighbours import (
    Grid,
    assign_cells,
    cell_coords,
    column_stripes,
    counting_sort,
    full_stencil_column,
    gather_rows,
    half_stencil,
    max_drift2,
    minimum_image,
)
from .options import (
    BOUNDARY_ADAMI,
    BOUNDARY_DYNAMIC,
    CORRECTION_NONE,
    DELTA_FOURTAKAS,
    DELTA_NONE,
    SLIP_FREE_SLIP,
    VISCOUS_MONAGHAN_CLEARY,
)
from .thin_bodies import (
    LINE_AX,
    LINE_AY,
    FaceStates,
    crossed_body,
    layer_shift,
    line_offset,
)


class SchemeParams(NamedTuple):
    """Physical and numerical constants of the scheme, in SI units (see ``SolverConfig``)."""

    kernel_id: int
    h: float
    dim: int
    rho0: float
    c0: float
    eos_id: int
    eos_p1: float
    eos_p2: float
    gx: float
    gy: float
    fx: float
    """Body force besides gravity (``SolverConfig.body_force``) [m/s^2], x component."""
    fy: float
    alpha: float
    beta: float
    nu: float
    delta_id: int
    delta: float
    boundary_id: int
    slip_id: int
    """Viscous wall condition of Adami walls (``options.WALL_SLIP_IDS``)."""
    correction_id: int
    """Kernel-gradient correction (``options.KERNEL_CORRECTION_IDS``)."""
    viscous_id: int
    """Laminar viscous term (``options.VISCOUS_TERM_IDS``)."""
    gradient_factor: float
    """Planted fault (``config.Faults``): factor on dW/dr, 1 in the correct solver."""
    pressure_one_side: bool
    """Planted fault: pressure term (p_i + p_j) / rho_i^2; False in the correct solver."""
    wall_hydrostatic: float
    """Planted fault: factor on the (g - a_w) term of the Adami wall pressure, 1 in the correct solver."""
    body_p_rho2_floor: float
    """Floor on the fluid's p / rho^2 in its pairs with a thin body's particles (``pairs_in_range``): 0, so
    that a body, like the clipped Adami wall state, never pulls on fluid in tension; -inf restores the
    unclipped pair (tests only)."""


@njit(cache=True, inline="always")
def diffusive_viscosity(nu: float, viscous_id: int) -> float:
    """The kinematic viscosity [m^2/s] that sets the viscous time-step bound 0.125 h^2 / nu.

    Morris, Fox & Zhu's (1997) term is nu lap(v) on every mode, so it is nu. Monaghan's pairwise-radial
    form (Monaghan 2005, section 5.3) acts as nu (lap(v) + 2 grad(div v)), which is nu on a
    divergence-free (transverse) mode and 3 nu on a compressive (longitudinal) one: lap(v) = grad(div v)
    = -k^2 v there. Its stiffest mode diffuses three times as fast, so its bound is a third
    (tests/test_viscous_terms.py measures the operator and this factor on the same lattice sums).
    """
    if viscous_id == VISCOUS_MONAGHAN_CLEARY:
        return 3.0 * nu
    return nu


class SortBuffers(NamedTuple):
    """Work arrays of the cell sort, allocated once per run, and the sort's state across steps."""

    cell: np.ndarray
    cell_start: np.ndarray
    cursor: np.ndarray
    order: np.ndarray
    scratch_fields: np.ndarray
    scratch_tags: np.ndarray
    stripes: np.ndarray
    """First column of each stripe of the pair loop, then ncx (``neighbours.column_stripes``)."""
    n_stripes: np.ndarray
    """[number of stripes, number of sorts so far, 1 if the pair lists of the last sort are complete]."""
    max_drift: float
    """Re-sort when a particle has moved this far since the last sort [m] (half the cell skin)."""
    list_radius: float
    """Pairs closer than this at the sort are listed [m]: the support radius plus twice ``max_drift``."""
    pair_j: np.ndarray
    """``PAIRS_PER_PARTICLE`` slots per particle: its half-stencil neighbours j > i closer than
    ``list_radius`` at the last sort (``build_pair_lists``)."""
    n_pairs: np.ndarray
    """Number of listed neighbours of each particle."""
    cost_start: np.ndarray
    """Cumulative pair-loop cost before each cell (``pair_cost_start``), by which the stripes are cut."""


PAIR_LOOP_STRIPES = 16
"""Column stripes the pair loop is cut into (at most; see ``neighbours.column_stripes``), whatever the number
of threads: 8 per thread on this project's 2 cores, enough for stripes of about equal cost to balance them.
The stripes fix the order in which each particle's pair sums are added (``compute_rates``), so a count tied
to the threads made a run's round-off depend on them: the gate transfer's runs on one and on two threads
differed from t = 0.9 s on (1e-9 of the kinetic energy) and ended with final levels 3.35 and 2.11 % off
h_f. With a fixed count every thread count gives the same run to the bit."""


PAIRS_PER_PARTICLE = 40
"""Slots of each particle's pair list. The half stencil splits a particle's neighbours by cell, not by
direction: on average a particle lists half of the about 28 neighbours within R (1 + skin) at h = 1.3 dx
(pi (1.15 x 2.6)^2), but the first particle of a cell lists up to all of them, and a compressed or
disordered region more. A particle with more than this makes the lists of that sort incomplete, and the
pair loop then reads the cells (correct, slower)."""


def make_sort_buffers(
    n: int, grid: Grid, max_drift: float, radius: float, max_stripes: int = PAIR_LOOP_STRIPES
) -> SortBuffers:
    """Allocate the work arrays of ``sort_particles`` for n particles on ``grid``; ``max_drift`` [m] is the
    displacement since the last sort that triggers the next one (0 sorts at every evaluation), ``radius`` the
    support radius [m], ``max_stripes`` the most column stripes the pair loop is cut into (tests vary it)."""
    return SortBuffers(
        cell=np.empty(n, dtype=np.int64),
        cell_start=np.empty(grid.n_cells + 1, dtype=np.int64),
        cursor=np.empty(grid.n_cells, dtype=np.int64),
        order=np.empty(n, dtype=np.int64),
        scratch_fields=np.empty((N_FIELDS, n)),
        scratch_tags=np.empty((N_TAGS, n), dtype=np.int64),
        stripes=np.empty(max(max_stripes, 1) + 1, dtype=np.int64),
        n_stripes=np.zeros(3, dtype=np.int64),
        max_drift=float(max_drift),
        list_radius=float(radius + 2.0 * max_drift),
        pair_j=np.empty(n * PAIRS_PER_PARTICLE, dtype=np.int32),
        n_pairs=np.zeros(n, dtype=np.int32),
        cost_start=np.zeros(grid.n_cells + 1, dtype=np.int64),
    )


@njit(cache=True)
def sort_particles(fields: np.ndarray, tags: np.ndarray, grid: Grid, buffers: SortBuffers) -> None:
    """Stage 1: reorder every particle array by cell, if a particle has moved more than ``buffers.max_drift``
    since the last sort (or at the first call); ``buffers.cell_start`` then indexes the cells and
    ``buffers.stripes`` the column stripes of the pair loop, of about equal cost (``pair_cost_start``)."""
    drift2 = max_drift2(
        fields[F_X], fields[F_Y], fields[F_X_SORT], fields[F_Y_SORT], grid.period_x, grid.period_y
    )
    if drift2 <= buffers.max_drift * buffers.max_drift and buffers.n_stripes[1] > 0:
        return
    assign_cells(fields[F_X], fields[F_Y], grid, buffers.cell)
    counting_sort(buffers.cell, buffers.cell_start, buffers.cursor, buffers.order)
    gather_rows(fields, buffers.order, buffers.scratch_fields)
    gather_rows(tags, buffers.order, buffers.scratch_tags)
    fields[F_X_SORT] = fields[F_X]
    fields[F_Y_SORT] = fields[F_Y]
    buffers.n_stripes[1] += 1
    buffers.n_stripes[2] = build_pair_lists(
        fields[F_X],
        fields[F_Y],
        tags[T_KIND],
        buffers.cell_start,
        grid,
        buffers.list_radius,
        buffers.pair_j,
        buffers.n_pairs,
    )
    pair_cost_start(buffers.cell_start, buffers.n_pairs, buffers.n_stripes[2] == 1, buffers.cost_start)
    buffers.n_stripes[0] = column_stripes(buffers.cost_start, grid.ncx, grid.ncy, buffers.stripes)


@njit(cache=True, parallel=True)
def build_pair_lists(
    x: np.ndarray,
    y: np.ndarray,
    kind: np.ndarray,
    cell_start: np.ndarray,
    grid: Grid,
    list_radius: float,
    pair_j: np.ndarray,
    n_pairs: np.ndarray,
) -> int:
    """List every particle's half-stencil neighbours (those ``compute_rates`` visits) closer than
    ``list_radius``, at the sorted positions; 1 if every list fitted its ``PAIRS_PER_PARTICLE`` slots, else 0.
    A pair of two wall or body particles (``kind`` not fluid) is not listed: no equation of the pair loop
    acts between them, and a wall particle's list then holds only its fluid neighbours.

    With list_radius = R + 2 max_drift, a pair closer than R at any time before the next sort is listed
    (Verlet 1967), so the pair loop reads about 14 listed candidates per particle instead of the 40 of its
    cells.
    """
    r2_list = list_radius * list_radius
    n_full = 0
    for i in prange(x.size):
        cx, cy = cell_coords(x[i], y[i], grid)
        slices = half_stencil(cell_start, i, cx, cy, grid)
        base = i * PAIRS_PER_PARTICLE
        count = 0
        fluid_i = kind[i] == FLUID
        for part in range(4):
            for j in range(slices[2 * part], slices[2 * part + 1]):
                if not fluid_i and kind[j] != FLUID:
                    continue
                rx = minimum_image(x[i] - x[j], grid.period_x)
                ry = minimum_image(y[i] - y[j], grid.period_y)
                if rx * rx + ry * ry < r2_list:
                    if count < PAIRS_PER_PARTICLE:
                        pair_j[base + count] = j
                    count += 1
        n_pairs[i] = min(count, PAIRS_PER_PARTICLE)
        if count > PAIRS_PER_PARTICLE:
            n_full += 1
    return 1 if n_full == 0 else 0


PAIR_COST_PER_PARTICLE = 2
"""Cost of visiting a particle in the pair loop (its reads, its share's writes), in units of one listed
pair, for ``pair_cost_start``."""


@njit(cache=True)
def pair_cost_start(
    cell_start: np.ndarray, n_pairs: np.ndarray, listed: bool, cost_start: np.ndarray
) -> None:
    """Cumulative pair-loop cost before each cell: ``cost_start[c]`` = sum over the particles i of the cells
    before c of ``PAIR_COST_PER_PARTICLE`` + its listed pairs (+ 0 when the lists are incomplete, so that the
    stripes then balance particles). ``neighbours.column_stripes`` cuts the stripes by it, so that a stripe
    of wall particles, which list only their fluid neighbours, is as wide as its small cost allows."""
    cost_start[0] = 0
    for c in range(cell_start.size - 1):
        cost = 0
        for i in range(cell_start[c], cell_start[c + 1]):
            cost += PAIR_COST_PER_PARTICLE + (n_pairs[i] if listed else 0)
        cost_start[c + 1] = cost_start[c] + cost


@njit(cache=True, parallel=True)
def equation_of_state(
    kind: np.ndarray, rho: np.ndarray, p: np.ndarray, p_rho2: np.ndarray, prm: SchemeParams
) -> None:
    """Stage 2: p_i = p(rho_i) for the fluid, and for the walls when they are dynamic boundaries.

    The EOS is ``reference_solver.eos.pressure`` (Tait: p = B [(rho / rho0)^gamma - 1], Monaghan 1994;
    Batchelor 1967). Dynamic boundary particles get their pressure from their own density exactly like the
    fluid (Crespo et al. 2007, Comput. Mater. Contin. 5, 173, sec. 2).
    """
    for i in prange(rho.size):
        if kind[i] == FLUID or prm.boundary_id == BOUNDARY_DYNAMIC:
            p_i = pressure(prm.eos_id, rho[i], prm.rho0, prm.c0, prm.eos_p1, prm.eos_p2)
            p[i] = p_i
            p_rho2[i] = p_i / (rho[i] * rho[i])


@njit(cache=True, parallel=True)
def adami_wall_state(
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    rho: np.ndarray,
    p: np.ndarray,
    p_rho2: np.ndarray,
    mass: np.ndarray,
    volume: np.ndarray,
    awx: np.ndarray,
    awy: np.ndarray,
    wvx: np.ndarray,
    wvy: np.ndarray,
    kind: np.ndarray,
    cell_start: np.ndarray,
    grid: Grid,
    prm: SchemeParams,
) -> None:
    """Stage 3 (Adami walls): pressure, density, mass and no-slip velocity of every wall and body particle w.

    Over the fluid particles f within the support of w (Adami, Hu & Adams 2012, J. Comput. Phys. 231, 7057):

    * p_w = [sum_f p_f W_wf + (g + f - a_w) . sum_f rho_f r_wf W_wf] / sum_f W_wf (eq. 27,
      ``equations.adami_wall_pressure``), a_w the wall's acceleration (``awx``, ``awy``), g + f the body
      acceleration of the fluid (gravity and the body force);
    * rho_w = rho(p_w) through the inverse EOS (eq. 28), and the mass m_w = rho_w V_w with V_w the wall
      particle's lattice volume (``F_VOLUME``, dx^dim), the volume of the fluid particles it mirrors. Adami
      et al. give p_w and rho_w; the mass is this solver's: the symmetric pressure force of a fluid particle
      i, -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2) grad_i W_ij, cancels its own p_i term only if the masses
      m_j = rho_j V_j are continuous across the wall. With a fixed wall mass rho0 V_w the fluid next to the
      wall is pulled into it by about (p_i / rho_i) (rho_w - rho0) / (rho_w h), which grows as 1 / dx
      (-0.15 g, -0.31 g, -0.62 g in the bed row of 0.9 m of water at dx = 0.05, 0.025, 0.0125 m;
      docs/still_water.md). Moving bodies keep m_b = rho0 V_b: with the per-face masses rho_w V_b of the
      thin-body states (``thin_body_states``) a splash particle went through the gate of ``gate_transfer`` at
      t = 2.56 s at dx = 0.02 m, with rho0 V_b the same run reached its steady-state stop (one run each,
      2026-12-16); the bed-row imbalance the fix removes is a still-water effect of fixed walls;
    * p_w is clipped at zero (a choice of this solver, not of the paper): a negative extrapolated pressure,
      e.g. at a free surface along a rising gate, would pull the fluid into the wall, as the clamp rho >= rho0
      of dynamic boundaries prevents for those (Crespo et al. 2015). Without it, fluid went through the
      3 cm gate of the ``gate_transfer`` case at dx = 2 cm near the upstream free surface;
    * ghost velocity for the viscous terms: with ``wall_slip="no_slip"`` 2 v_w - <v_f>, v_w the prescribed
      wall velocity and <v_f> = sum_f v_f W_wf / sum_f W_wf the fluid velocity extrapolated to the wall
      (eqs. 22-23), so that the velocity difference of a fluid-wall pair is that across a wall at rest
      relative to v_w. With ``"free_slip"`` only the normal component is reflected
      (``free_slip_ghost_velocity``): v_g = <v_f> - 2 [(<v_f> - v_w) . n_w] n_w, n_w the wall normal, so
      that a fluid-wall pair sees the no-slip ghost's normal velocity difference (the wall is impermeable
      at v_w . n_w, and a particle approaching it is resisted by the viscous terms as by a no-slip wall)
      and the extrapolated fluid's tangential one (u_ab = v_a - <v_f> along the wall: no force on a
      uniform flow along it). Adami et al. write the no-slip condition; this free slip is the solver's
      reading of it, eq. 23 applied to the normal component. The ghost <v_f> itself, without any
      reflection (this solver's free slip until 2026-12-16), also moved the wall with the fluid's *normal*
      velocity, so the viscous terms never resisted an approach to the wall, and its Laplacian saw a
      wall-normal velocity that is even about the wall where the mirror flow's is odd
      (``tests/test_free_slip.py``). The reflection is not what keeps particles out: in the standing wave
      at dx = 0.0125 m (cubic spline, h/dx = 2) single particles of the first fluid column drift from dx/2
      to 0.3 mm behind the wall line within 2 s with and without it (docs/code_verification.md, 4.1).
      In a flow sheared along the wall v_a - <v_f> is of order dx du/dn, a residual stress that vanishes
      as dx -> 0. n_w is the direction of sum_b (x_w - x_b) W_wb
      over the other wall and body particles b in the support (away from the wall material: exact on a
      straight wall, the bisector at a corner, unaffected by where the fluid stands), turned to point to
      the fluid side, (sum_f (x_f - x_w) W_wf) . n_w > 0; where the wall particles balance (|sum| below
      1e-6 of h sum_b W_wb) it is the direction to the fluid, sum_f (x_f - x_w) W_wf.

    A wall particle with no fluid near it gets p_w = 0, rho_w = rho0, m_w = rho0 V_w and its own velocity.

    The sums run over all fluid particles within the support, so a body thinner than the support (a gate
    plate with water on both faces) extrapolates from both faces.
    """
    h = prm.h
    r2_max = (kernel_radius(prm.kernel_id) * h) ** 2
    for w in prange(x.size):
        if kind[w] == FLUID:
            continue
        xw = x[w]
        yw = y[w]
        sum_w = 0.0
        sum_pw = 0.0
        sum_rx = 0.0
        sum_ry = 0.0
        sum_vx = 0.0
        sum_vy = 0.0
        free = prm.slip_id == SLIP_FREE_SLIP
        sum_bw = 0.0
        sum_bx = 0.0
        sum_by = 0.0
        cx, cy = cell_coords(xw, yw, grid)
        for d in range(3):
            slices = full_stencil_column(cell_start, cx, cy, d, grid)
            for part in range(2):
                for f in range(slices[2 * part], slices[2 * part + 1]):
                    fluid_f = kind[f] == FLUID
                    if not (fluid_f or free):
                        continue
                    rx = minimum_image(xw - x[f], grid.period_x)
                    ry = minimum_image(yw - y[f], grid.period_y)
                    r2 = rx * rx + ry * ry
                    if r2 >= r2_max:
                        continue
                    wwf = kernel_w(prm.kernel_id, math.sqrt(r2), h, prm.dim)
                    if not fluid_f:  # the wall's own particles: its normal, for free slip
                        sum_bw += wwf
                        sum_bx += rx * wwf
                        sum_by += ry * wwf
                        continue
                    sum_w += wwf
                    sum_pw += p[f] * wwf
                    sum_rx += rho[f] * rx * wwf
                    sum_ry += rho[f] * ry * wwf
                    sum_vx += vx[f] * wwf
                    sum_vy += vy[f] * wwf
        pw, rho_w, p_rho2_w, gvx, gvy = extrapolated_state(
            sum_w, sum_pw, sum_rx, sum_ry, sum_vx, sum_vy, vx[w], vy[w], awx[w], awy[w], prm
        )
        if free and sum_w > 0.0:
            gvx, gvy = free_slip_ghost_velocity(
                gvx, gvy, vx[w], vy[w], sum_bx, sum_by, sum_bw * h, -sum_rx, -sum_ry
            )
        p[w] = pw
        rho[w] = rho_w
        p_rho2[w] = p_rho2_w
        if kind[w] == WALL:  # bodies keep rho0 V_b: see the docstring
            mass[w] = rho_w * volume[w]
        wvx[w] = gvx
        wvy[w] = gvy


@njit(cache=True, inline="always")
def free_slip_ghost_velocity(
    gvx: float,
    gvy: float,
    vwx: float,
    vwy: float,
    bx: float,
    by: float,
    b_scale: float,
    fx: float,
    fy: float,
) -> tuple[float, float]:
    """Free-slip ghost velocity v_g = <v_f> - 2 [(<v_f> - v_w) . n] n of a wall particle: the extrapolated
    fluid velocity <v_f> = (gvx, gvy) with its normal component reflected about the wall's, as eq. 23 of
    Adami, Hu & Adams (2012) reflects the whole of it for no slip (see ``adami_wall_state``).

    n is the direction of b = (bx, by) = sum_b (x_w - x_b) W_wb over the wall's own particles, turned so
    that n . f > 0 with f = (fx, fy) a vector towards the fluid; where |b| <= 1e-6 ``b_scale`` (the wall
    particles balance), n is the direction of f. Returns (gvx, gvy) unchanged when both vanish.

    >>> free_slip_ghost_velocity(0.3, -0.2, 0.0, 0.0, -1.0, 0.0, 1.0, 2.0, 0.5)  # wall normal along x
    (-0.3, -0.2)
    """
    nx = bx
    ny = by
    norm = math.sqrt(nx * nx + ny * ny)
    if norm <= 1e-6 * b_scale:
        nx = fx
        ny = fy
        norm = math.sqrt(nx * nx + ny * ny)
    if norm <= 0.0:
        return gvx, gvy
    if nx * fx + ny * fy < 0.0:
        norm = -norm
    nx /= norm
    ny /= norm
    vn = (gvx - vwx) * nx + (gvy - vwy) * ny
    return gvx - 2.0 * vn * nx, gvy - 2.0 * vn * ny


BONET_LOK_MIN_DET = 0.1
"""Below this determinant of M_i the Bonet & Lok correction falls back to L_i = I. M_i is about the identity
for a full support on a regular lattice (det 1.02 with the cubic spline at h = 1.3 dx); the top row of a flat
free surface has det 0.39, the row below 0.90, and no particle of a square free block falls back: only
particles that have lost most of their support (splashes, a particle with one or two neighbours) do, where
inverting M_i would amplify the gradient without bound."""


@njit(cache=True, parallel=True)
def kernel_correction_matrices(
    x: np.ndarray,
    y: np.ndarray,
    rho: np.ndarray,
    mass: np.ndarray,
    kind: np.ndarray,
    x_sort: np.ndarray,
    y_sort: np.ndarray,
    cell_start: np.ndarray,
    grid: Grid,
    prm: SchemeParams,
    lmat: np.ndarray,
) -> None:
    """Stage 3b (``kernel_correction="bonet_lok"``): the correction matrix L_i of every particle.

    For a fluid particle i, over all its neighbours j (fluid, wall, body) with volumes V_j = m_j / rho_j
    (Bonet & Lok 1999, Comput. Methods Appl. Mech. Engrg. 180, 97, sec. 3.2):

        M_i = sum_j V_j grad_i W_ij (x) r_ji,    (M_i)_ab = sum_j V_j (-dW/dr / r) r_ij,a r_ij,b,
        L_i = M_i^-1,

    so that the corrected gradient sum_j V_j (f_j - f_i) L_i grad_i W_ij of a linear field f is exact. M_i is
    symmetric, so L_i is. Where det M_i < ``BONET_LOK_MIN_DET`` (near-singular, a particle with most of its
    support missing), and for wall and body particles, L_i = I. ``lmat`` rows are L11, L12, L21, L22. M_i is
    built from the true kernel derivative, so a planted ``gradient_factor`` still acts on the corrected
    gradient. The same (wrapped) cells as the pair loop are read, every neighbour of i once, and only i's
    entries are written: a gather, free of races.
    """
    h = prm.h
    r2_max = (kernel_radius(prm.kernel_id) * h) ** 2
    r2_min = 1e-12 * h * h
    for i in prange(x.size):
        l11 = 1.0
        l12 = 0.0
        l22 = 1.0
        if kind[i] == FLUID:
            cx, cy = cell_coords(x_sort[i], y_sort[i], grid)
            m11 = 0.0
            m12 = 0.0
            m22 = 0.0
            for d in range(3):
                slices = full_stencil_column(cell_start, cx, cy, d, grid)
                for part in range(2):
                    for j in range(slices[2 * part], slices[2 * part + 1]):
                        rx = minimum_image(x[i] - x[j], grid.period_x)
                        ry = minimum_image(y[i] - y[j], grid.period_y)
                        r2 = rx * rx + ry * ry
                        if r2 >= r2_max or r2 < r2_min:
                            continue
                        r = math.sqrt(r2)
                        f = -mass[j] / rho[j] * kernel_dwdr(prm.kernel_id, r, h, prm.dim) / r
                        m11 += f * rx * rx
                        m12 += f * rx * ry
                        m22 += f * ry * ry
            det = m11 * m22 - m12 * m12
            if det >= BONET_LOK_MIN_DET:
                l11 = m22 / det
                l12 = -m12 / det
                l22 = m11 / det
        lmat[0, i] = l11
        lmat[1, i] = l12
        lmat[2, i] = l12
        lmat[3, i] = l22


@njit(cache=True, inline="always")
def extrapolated_state(
    sum_w: float,
    sum_pw: float,
    sum_rx: float,
    sum_ry: float,
    sum_vx: float,
    sum_vy: float,
    vwx: float,
    vwy: float,
    awx: float,
    awy: float,
    prm: SchemeParams,
) -> tuple[float, float, float, float, float]:
    """(p_w, rho_w, p_w / rho_w^2, ghost vx, ghost vy) of a dummy wall particle from its fluid sums, as in
    ``adami_wall_state``: eq. 27 with the body acceleration g + f, clipped at zero, the inverse EOS, the
    no-slip ghost velocity 2 v_w - <v_f> (or <v_f> for free slip) (Adami, Hu & Adams 2012); p_w = 0,
    rho_w = rho0 and its own velocity v_w when no fluid is near."""
    if sum_w <= 0.0:
        return 0.0, prm.rho0, 0.0, vwx, vwy
    sum_rx *= prm.wall_hydrostatic
    sum_ry *= prm.wall_hydrostatic
    bx = prm.gx + prm.fx
    by = prm.gy + prm.fy
    pw = max(adami_wall_pressure(sum_pw, sum_rx, sum_ry, sum_w, bx, by, awx, awy), 0.0)
    rho_w = density_from_pressure(prm.eos_id, pw, prm.rho0, prm.c0, prm.eos_p1, prm.eos_p2)
    if prm.slip_id == SLIP_FREE_SLIP:
        return pw, rho_w, pw / (rho_w * rho_w), sum_vx / sum_w, sum_vy / sum_w
    return pw, rho_w, pw / (rho_w * rho_w), 2.0 * vwx - sum_vx / sum_w, 2.0 * vwy - sum_vy / sum_w


@njit(cache=True, parallel=True)
def thin_body_states(
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    rho: np.ndarray,
    p: np.ndarray,
    p_rho2: np.ndarray,
    mass: np.ndarray,
    volume: np.ndarray,
    wvx: np.ndarray,
    wvy: np.ndarray,
    kind: np.ndarray,
    body: np.ndarray,
    cell_start: np.ndarray,
    grid: Grid,
    prm: SchemeParams,
    lines: np.ndarray,
    rho_b: np.ndarray,
    p_rho2_b: np.ndarray,
    wvx_b: np.ndarray,
    wvy_b: np.ndarray,
) -> None:
    """Stage 3b (Adami walls, moving bodies): the per-face states of ``reference_solver.thin_bodies``.

    A body particle w of body b gets two Adami states (eq. 27, ``extrapolated_state``), each from the fluid
    on one side of b's core line only: the negative side's into the ordinary rows (``p``, ``rho``,
    ``p_rho2``, ``wvx``, ``wvy``, replacing ``adami_wall_state``'s two-sided average), the positive side's
    into ``rho_b`` ... ``wvy_b``, the arrays of ``FaceStates`` (passed one by one: numba's parallel loops
    lose writes into arrays held by a named tuple).
    """
    h = prm.h
    r2_max = (kernel_radius(prm.kernel_id) * h) ** 2
    for a in prange(x.size):
        if kind[a] == FLUID or kind[a] == WALL:
            continue
        xa = x[a]
        ya = y[a]
        b = body[a]
        n_w = 0.0  # sums over the fluid on the negative side
        n_p = 0.0
        n_rx = 0.0
        n_ry = 0.0
        n_vx = 0.0
        n_vy = 0.0
        q_w = 0.0  # sums over the fluid on the positive side
        q_p = 0.0
        q_rx = 0.0
        q_ry = 0.0
        q_vx = 0.0
        q_vy = 0.0
        cx, cy = cell_coords(xa, ya, grid)
        for d in range(3):
            slices = full_stencil_column(cell_start, cx, cy, d, grid)
            for part in range(2):
                for f in range(slices[2 * part], slices[2 * part + 1]):
                    if kind[f] != FLUID:
                        continue
                    rx = minimum_image(xa - x[f], grid.period_x)
                    ry = minimum_image(ya - y[f], grid.period_y)
                    r2 = rx * rx + ry * ry
                    if r2 >= r2_max:
                        continue
                    wwf = kernel_w(prm.kernel_id, math.sqrt(r2), h, prm.dim)
                    if line_offset(lines, b, x[f], y[f]) >= 0.0:
                        q_w += wwf
                        q_p += p[f] * wwf
                        q_rx += rho[f] * rx * wwf
                        q_ry += rho[f] * ry * wwf
                        q_vx += vx[f] * wwf
                        q_vy += vy[f] * wwf
                    else:
                        n_w += wwf
                        n_p += p[f] * wwf
                        n_rx += rho[f] * rx * wwf
                        n_ry += rho[f] * ry * wwf
                        n_vx += vx[f] * wwf
                        n_vy += vy[f] * wwf
        awx = lines[b, LINE_AX]
        awy = lines[b, LINE_AY]
        pw, rw, prw, gvx, gvy = extrapolated_state(
            n_w, n_p, n_rx, n_ry, n_vx, n_vy, vx[a], vy[a], awx, awy, prm
        )
        p[a] = pw
        rho[a] = rw
        p_rho2[a] = prw
        wvx[a] = gvx
        wvy[a] = gvy
        pw, rw, prw, gvx, gvy = extrapolated_state(
            q_w, q_p, q_rx, q_ry, q_vx, q_vy, vx[a], vy[a], awx, awy, prm
        )
        rho_b[a] = rw
        p_rho2_b[a] = prw
        wvx_b[a] = gvx
        wvy_b[a] = gvy


@njit(cache=True, parallel=True)
def dynamic_wall_state(
    vx: np.ndarray, vy: np.ndarray, wvx: np.ndarray, wvy: np.ndarray, kind: np.ndarray
) -> None:
    """Stage 3 (dynamic walls): the viscous velocity of a wall particle is its own prescribed velocity.

    Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007) are ordinary SPH neighbours with an
    imposed position and velocity; their density is integrated by the continuity equation like the fluid's.
    """
    for w in prange(vx.size):
        if kind[w] != FLUID:
            wvx[w] = vx[w]
            wvy[w] = vy[w]


@njit(cache=True, inline="always", error_model="numpy")
def pair_rates(
    rx: float,
    ry: float,
    r2: float,
    vx_ab: float,
    vy_ab: float,
    ux_ab: float,
    uy_ab: float,
    rho_a: float,
    rho_b: float,
    p_rho2_a: float,
    p_rho2_b: float,
    m_a: float,
    m_b: float,
    fluid_b: bool,
    prm: SchemeParams,
    c11: float,
    c12: float,
    c21: float,
    c22: float,
) -> tuple[float, float, float, float, float, float]:
    """The terms of ``compute_rates`` for one pair, a fluid particle a and a neighbour b, for both of them.

    r_ab = (rx, ry), v_ab the velocity difference (continuity), u_ab the one the viscous terms use (b's
    viscous velocity ``F_WVX`` when b is a wall). Returns (d rho_a, d rho_b, dv_a (x, y), dv_b (x, y)), the
    contributions to the rates of a and of b. Every term is antisymmetric in the pair up to the neighbour's
    mass (grad_b W_ba = -grad_a W_ab, v_ba = -v_ab), so a pair is evaluated once; b's acceleration and its
    diffusion term are meaningful only when b is fluid, its continuity term also for a dynamic wall.

    With a kernel correction (``prm.correction_id``), grad_a W_ab is replaced in the gradient terms
    (continuity, pressure, artificial viscosity) by C grad_a W_ab, C = (c11 c12; c21 c22) = (L_a + L_b) / 2
    (``kernel_correction_matrices``): the same matrix for both particles of the pair, so the corrected
    gradient stays antisymmetric, the pair is still evaluated once, and the pressure and viscous forces
    still conserve linear momentum exactly (angular momentum only approximately). The laminar viscosity
    (either form, ``prm.viscous_id``) and the density diffusion, written with dW/dr, keep the uncorrected
    kernel derivative.
    """
    h = prm.h
    eta2 = 0.01 * h * h
    r = math.sqrt(r2)
    dwdr = kernel_dwdr(prm.kernel_id, r, h, prm.dim) * prm.gradient_factor
    dwdr_r = dwdr / r
    dwx = dwdr_r * rx
    dwy = dwdr_r * ry
    if prm.correction_id != CORRECTION_NONE:
        dwx, dwy = c11 * dwx + c12 * dwy, c21 * dwx + c22 * dwy
    cont = continuity_rate(1.0, vx_ab, vy_ab, dwx, dwy)
    pj_a = p_rho2_b
    pj_b = p_rho2_a
    if prm.pressure_one_side:  # planted fault: p_j / rho_i^2 in place of p_j / rho_j^2
        ratio = (rho_b * rho_b) / (rho_a * rho_a)
        pj_a = p_rho2_b * ratio
        pj_b = p_rho2_a / ratio
    pi_ab = 0.0
    if prm.alpha > 0.0 or prm.beta > 0.0:
        vr = ux_ab * rx + uy_ab * ry
        pi_ab = artificial_viscosity(vr, r2, h, prm.c0, 0.5 * (rho_a + rho_b), prm.alpha, prm.beta, eta2)
    f_a = pressure_factor(m_b, p_rho2_a, pj_a) - m_b * pi_ab
    f_b = pressure_factor(m_a, p_rho2_b, pj_b) - m_a * pi_ab
    ax_a = f_a * dwx
    ay_a = f_a * dwy
    ax_b = -f_b * dwx
    ay_b = -f_b * dwy
    if prm.nu > 0.0 and prm.viscous_id == VISCOUS_MONAGHAN_CLEARY:
        vr_u = ux_ab * rx + uy_ab * ry
        pi_nu = monaghan_cleary_viscosity(vr_u, r2, rho_a, rho_b, prm.nu, prm.dim, eta2)
        ax_a -= m_b * pi_nu * dwdr_r * rx
        ay_a -= m_b * pi_nu * dwdr_r * ry
        ax_b += m_a * pi_nu * dwdr_r * rx
        ay_b += m_a * pi_nu * dwdr_r * ry
    elif prm.nu > 0.0:
        lam = laminar_viscosity_factor(1.0, rho_a, rho_b, prm.nu, r, dwdr, eta2)
        ax_a += m_b * lam * ux_ab
        ay_a += m_b * lam * uy_ab
        ax_b -= m_a * lam * ux_ab
        ay_b -= m_a * lam * uy_ab
    drho_a = m_b * cont
    drho_b = m_a * cont
    if prm.delta_id != DELTA_NONE and fluid_b:
        drho_ba = rho_b - rho_a
        if prm.delta_id == DELTA_FOURTAKAS:
            rho_ab = 0.5 * (rho_a + rho_b)
            c2_ab = sound_speed_squared(prm.eos_id, rho_ab, prm.rho0, prm.c0, prm.eos_p1, prm.eos_p2)
            drho_ba -= hydrostatic_density_difference(rho_ab, c2_ab, prm.gx, prm.gy, rx, ry)
        dd = density_diffusion(prm.delta, h, prm.c0, 1.0, drho_ba, r, dwdr, eta2) / (rho_a * rho_b)
        drho_a += m_b * rho_a * dd  # V_b = m_b / rho_b: one division for both volumes
        drho_b -= m_a * rho_b * dd
    return drho_a, drho_b, ax_a, ay_a, ax_b, ay_b


@njit(cache=True, error_model="numpy")
def virtual_layers(
    f: int,
    w: int,
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    rho: np.ndarray,
    p_rho2: np.ndarray,
    mass: np.ndarray,
    m_w: float,
    rho_w: float,
    p_rho2_w: float,
    ux_w: float,
    uy_w: float,
    sx: float,
    sy: float,
    prm: SchemeParams,
) -> tuple[float, float, float]:
    """Rates of the fluid particle f from the copies of body particle w shifted by k (sx, sy), k = 1, 2, ...,
    within the support (``reference_solver.thin_bodies``): each a wall particle with w's face mass ``m_w``
    (rho_w V_w), velocity and face state (``rho_w``, ``p_rho2_w``, viscous velocity difference ``ux_w``,
    ``uy_w``). Returns
    (d rho_f, dv_f (x, y))."""
    r2_max = (kernel_radius(prm.kernel_id) * prm.h) ** 2
    drho_f = 0.0
    ax_f = 0.0
    ay_f = 0.0
    reach = math.sqrt(r2_max) / math.sqrt(sx * sx + sy * sy) + 1.0
    for k in range(1, int(reach) + 2):
        rx = x[f] - (x[w] + k * sx)
        ry = y[f] - (y[w] + k * sy)
        r2 = rx * rx + ry * ry
        if r2 >= r2_max:
            continue
        d_a, _, ax_a, ay_a, _, _ = pair_rates(
            rx, ry, r2, vx[f] - vx[w], vy[f] - vy[w], ux_w, uy_w, rho[f], rho_w,
            max(p_rho2[f], prm.body_p_rho2_floor), p_rho2_w,
            mass[f], m_w, False, prm, 1.0, 0.0, 0.0, 1.0,
        )  # fmt: skip
        drho_f += d_a
        ax_f += ax_a
        ay_f += ay_a
    return drho_f, ax_f, ay_f


@njit(cache=True, inline="always", error_model="numpy")
def pairs_in_range(
    i: int,
    begin: int,
    end: int,
    listed: bool,
    pair_j: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    rho: np.ndarray,
    p_rho2: np.ndarray,
    mass: np.ndarray,
    wvx: np.ndarray,
    wvy: np.ndarray,
    kind: np.ndarray,
    lmat: np.ndarray,
    prm: SchemeParams,
    period_x: float,
    period_y: float,
    ax: np.ndarray,
    ay: np.ndarray,
    drho: np.ndarray,
    body: np.ndarray,
    faces: FaceStates,
) -> tuple[float, float, float]:
    """Every pair (i, j) within the support, j in [begin, end) or, when ``listed``, j in pair_j[begin:end]:
    adds j's share to the arrays and returns i's (d rho_i, dv_i (x, y)), which the caller adds once.
    r_ij is the minimum image in a periodic direction (``period_x``, ``period_y`` > 0); ``lmat`` holds the
    kernel-correction matrices, read only when the correction is on.

    With thin bodies (``faces.lines`` has rows, ``reference_solver.thin_bodies``) a fluid particle meets a
    body particle in the state of its own side of the body, and the copies of it behind the body
    (``virtual_layers``); a fluid pair across a body does not interact. In a fluid-body pair the fluid's
    p / rho^2 is floored at ``prm.body_p_rho2_floor`` (0): the body's face state is clipped at p >= 0 (Adami
    et al.'s wall pressure, ``equations.adami_wall_pressure``), and so is the fluid's own share, so that a
    body can push fluid but never pull it. Unclipped, a splash particle in tension (p = -70 kPa, rho = 959,
    after it rounded the gate's lower edge at 6 m/s) was drawn into and through the 3 cm gate of
    ``gate_transfer`` (dx = 0.02 m, one thread, t = 2.37 s): body particles behind it pull it on, where a
    wall R thick has deeper layers that push it back. Fixed walls keep the unclipped pair, which the
    exact-solution cases measure."""
    h = prm.h
    r2_max = (kernel_radius(prm.kernel_id) * h) ** 2
    r2_min = 1e-12 * h * h
    dynamic = prm.boundary_id == BOUNDARY_DYNAMIC
    corrected = prm.correction_id != CORRECTION_NONE
    lines = faces.lines
    thin = lines.shape[0] > 0
    xi = x[i]
    yi = y[i]
    fluid_i = kind[i] == FLUID
    drho_i = 0.0
    ax_i = 0.0
    ay_i = 0.0
    for k in range(begin, end):
        # An unsigned j: numba wraps every signed index that may be negative (a load of the array's length
        # and a conditional add per access, 13 accesses of j per pair), and the loop kept those lengths on
        # the stack; the values are the same to the bit.
        j = np.uint64(pair_j[k]) if listed else np.uint64(k)
        rx = minimum_image(xi - x[j], period_x)
        ry = minimum_image(yi - y[j], period_y)
        r2 = rx * rx + ry * ry
        if r2 >= r2_max or r2 < r2_min:
            continue
        fluid_j = kind[j] == FLUID
        c11 = 1.0
        c12 = 0.0
        c21 = 0.0
        c22 = 1.0
        if corrected:
            c11 = 0.5 * (lmat[0, i] + lmat[0, j])
            c12 = 0.5 * (lmat[1, i] + lmat[1, j])
            c21 = 0.5 * (lmat[2, i] + lmat[2, j])
            c22 = 0.5 * (lmat[3, i] + lmat[3, j])
        if fluid_i:
            rho_j = rho[j]
            p_rho2_j = p_rho2[j]
            m_j = mass[j]
            if fluid_j:
                if thin and crossed_body(lines, xi, yi, x[j], y[j]) >= 0:
                    continue
                ux = vx[i] - vx[j]
                uy = vy[i] - vy[j]
            else:
                if thin and kind[j] != WALL and line_offset(lines, body[j], xi, yi) >= 0.0:
                    rho_j = faces.rho[j]
                    p_rho2_j = faces.p_rho2[j]
                    ux = vx[i] - faces.wvx[j]
                    uy = vy[i] - faces.wvy[j]
                else:
                    ux = vx[i] - wvx[j]
                    uy = vy[i] - wvy[j]
                if thin and kind[j] != WALL:
                    sx, sy = layer_shift(lines, body[j], xi, yi)
                    if sx != 0.0 or sy != 0.0:
                        d, dvx, dvy = virtual_layers(
                            i, j, x, y, vx, vy, rho, p_rho2, mass, m_j, rho_j, p_rho2_j, ux, uy, sx, sy, prm
                        )
                        drho_i += d
                        ax_i += dvx
                        ay_i += dvy
            p_rho2_i = p_rho2[i]
            if thin and not fluid_j and kind[j] != WALL:
                p_rho2_i = max(p_rho2_i, prm.body_p_rho2_floor)
            d_a, d_b, ax_a, ay_a, ax_b, ay_b = pair_rates(
                rx, ry, r2, vx[i] - vx[j], vy[i] - vy[j], ux, uy, rho[i], rho_j, p_rho2_i, p_rho2_j,
                mass[i], m_j, fluid_j, prm, c11, c12, c21, c22,
            )  # fmt: skip
            drho_i += d_a
            ax_i += ax_a
            ay_i += ay_a
            if fluid_j:
                ax[j] += ax_b
                ay[j] += ay_b
                drho[j] += d_b
            elif dynamic:
                drho[j] += d_b
        elif fluid_j:  # i a wall or body particle: the fluid particle j is side a, r_ji = -r_ij
            rho_w = rho[i]
            p_rho2_w = p_rho2[i]
            m_w = mass[i]
            ux = vx[j] - wvx[i]
            uy = vy[j] - wvy[i]
            p_rho2_f = p_rho2[j]
            if thin and kind[i] != WALL:
                p_rho2_f = max(p_rho2_f, prm.body_p_rho2_floor)
                if line_offset(lines, body[i], x[j], y[j]) >= 0.0:
                    rho_w = faces.rho[i]
                    p_rho2_w = faces.p_rho2[i]
                    ux = vx[j] - faces.wvx[i]
                    uy = vy[j] - faces.wvy[i]
                sx, sy = layer_shift(lines, body[i], x[j], y[j])
                if sx != 0.0 or sy != 0.0:
                    d, dvx, dvy = virtual_layers(
                        j, i, x, y, vx, vy, rho, p_rho2, mass, m_w, rho_w, p_rho2_w, ux, uy, sx, sy, prm
                    )
                    ax[j] += dvx
                    ay[j] += dvy
                    drho[j] += d
            d_a, d_b, ax_a, ay_a, ax_b, ay_b = pair_rates(
                -rx, -ry, r2, vx[j] - vx[i], vy[j] - vy[i], ux, uy, rho[j], rho_w, p_rho2_f, p_rho2_w,
                mass[j], m_w, False, prm, c11, c12, c21, c22,
            )  # fmt: skip
            ax[j] += ax_a
            ay[j] += ay_a
            drho[j] += d_a
            if dynamic:
                drho_i += d_b
    return drho_i, ax_i, ay_i


@njit(cache=True, parallel=True, error_model="numpy")
def compute_rates(
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    rho: np.ndarray,
    p_rho2: np.ndarray,
    mass: np.ndarray,
    wvx: np.ndarray,
    wvy: np.ndarray,
    kind: np.ndarray,
    lmat: np.ndarray,
    x_sort: np.ndarray,
    y_sort: np.ndarray,
    cell_start: np.ndarray,
    stripes: np.ndarray,
    n_stripes: int,
    listed: bool,
    pair_j: np.ndarray,
    n_pairs: np.ndarray,
    grid: Grid,
    prm: SchemeParams,
    ax: np.ndarray,
    ay: np.ndarray,
    drho: np.ndarray,
    body: np.ndarray,
    faces: FaceStates,
) -> None:
    """Stage 4: acceleration and density rate of every particle, in one pass over the pairs.

    For a fluid particle i, summing over its neighbours j (fluid, wall or body):

        d rho_i / dt = sum_j m_j v_ij . grad_i W_ij                          (continuity, Monaghan 1992)
                       + delta-SPH diffusion over fluid j                     (Molteni & Colagrossi 2009,
                                                                               Fourtakas et al. 2019)
        d v_i / dt   = -sum_j m_j (p_i / rho_i^2 + p_j / rho_j^2 + Pi_ij) grad_i W_ij   (Monaghan 1992)
                       + sum_j m_j (mu_i + mu_j) / (rho_i rho_j) r_ij . grad_i W_ij / (r^2 + eta^2) v_ij
                                                                              (Morris et al. 1997, nu > 0)
                       + g + f

    or, with ``viscous_term = "monaghan_cleary"``, the laminar term as -sum_j m_j Pi^nu_ij grad_i W_ij,
    Pi^nu_ij = -(d + 2) nu (rho_i + rho_j) / (rho_i rho_j) v_ij . r_ij / (r^2 + eta^2) (Monaghan 2005;
    ``equations.monaghan_cleary_viscosity``), with the same viscous velocity of wall neighbours;

    with f the body force besides gravity (``SolverConfig.body_force``), Pi_ij Monaghan's artificial
    viscosity (c_ij = c0, rho_ij the mean density). For a dynamic-boundary wall particle only the continuity
    sum over its fluid neighbours is computed (Crespo et al. 2007); wall accelerations (the walls' own,
    prescribed) are left untouched.

    Each pair is evaluated once (``pair_rates``): particle i of cell (cx, cy) (its cell at the last sort,
    from ``x_sort``, ``y_sort``) meets the later particles of its own cell and those of the cells (cx, cy + 1)
    and (cx + 1, cy - 1 .. cy + 1), a half stencil that visits every neighbouring cell pair once, two slices
    of the column-major order (four where the stencil wraps, ``neighbours.half_stencil``); it adds j's share
    to j. The loop runs over the column stripes of ``neighbours.column_stripes`` (each a contiguous range of
    particles), the even ones in parallel, then the odd ones: a stripe writes only into its own columns and
    the first column of the next, so no two threads write one particle. Periodic in x, the last stripe also
    writes column 0, the first column of stripe 0: the number of stripes is even, so the last stripe is odd
    and runs in the second phase, stripe 0 in the first, and the wrap adds no race. With ``listed`` the
    candidates j of i are its pair list of the last sort (``build_pair_lists``, the same half stencil)
    instead of its cells' particles. ``lmat`` holds the kernel-correction matrices (read only when on).
    The sums start at g + f (fluid) and 0 in the first phase: each even stripe starts its own particles and
    those of the next stripe, which no other stripe writes in that phase, so the whole evaluation is two
    parallel loops (each a wake-up of the threads).
    """
    ncy = grid.ncy
    bx = prm.gx + prm.fx
    by = prm.gy + prm.fy
    for phase in range(2):
        for k in prange((n_stripes - phase + 1) // 2):
            stripe = 2 * k + phase
            if phase == 0:  # start the sums of this stripe and the next, which only this stripe writes now
                for i in range(
                    cell_start[stripes[stripe] * ncy], cell_start[stripes[min(stripe + 2, n_stripes)] * ncy]
                ):
                    if kind[i] == FLUID:
                        ax[i] = bx
                        ay[i] = by
                    drho[i] = 0.0
            for i in range(cell_start[stripes[stripe] * ncy], cell_start[stripes[stripe + 1] * ncy]):
                if listed:
                    base = i * PAIRS_PER_PARTICLE
                    d_i, ax_i, ay_i = pairs_in_range(
                        i, base, base + n_pairs[i], True, pair_j, x, y, vx, vy, rho, p_rho2, mass, wvx, wvy,
                        kind, lmat, prm, grid.period_x, grid.period_y, ax, ay, drho, body, faces,
                    )  # fmt: skip
                else:
                    cx, cy = cell_coords(x_sort[i], y_sort[i], grid)
                    slices = half_stencil(cell_start, i, cx, cy, grid)
                    d_i = 0.0
                    ax_i = 0.0
                    ay_i = 0.0
                    for part in range(4):
                        begin = slices[2 * part]
                        end = slices[2 * part + 1]
                        if begin < end:
                            d, dvx, dvy = pairs_in_range(
                                i, begin, end, False, pair_j, x, y, vx, vy, rho, p_rho2, mass, wvx, wvy,
                                kind, lmat, prm, grid.period_x, grid.period_y, ax, ay, drho, body, faces,
                            )  # fmt: skip
                            d_i += d
                            ax_i += dvx
                            ay_i += dvy
                drho[i] += d_i
                if kind[i] == FLUID:
                    ax[i] += ax_i
                    ay[i] += ay_i


@njit(cache=True)
def evaluate_rates(
    fields: np.ndarray,
    tags: np.ndarray,
    grid: Grid,
    buffers: SortBuffers,
    prm: SchemeParams,
    v_row: int,
    rho_row: int,
    faces: FaceStates,
) -> None:
    """One full evaluation (stages 1-4) at the positions ``F_X``, ``F_Y``.

    ``v_row`` and ``rho_row`` name the rows holding the velocity (x row; y is the next row) and density at
    which the rates are evaluated: the integrator's predicted values (``F_AUX_VX``, ``F_AUX_RHO``) or the
    current ones (``F_VX``, ``F_RHO``). For walls those rows hold the prescribed velocity, and for Adami
    walls the density row receives the extrapolated wall density. ``faces`` holds the thin-body condition's
    body lines and per-face states (``reference_solver.thin_bodies``; no lines: off).
    """
    sort_particles(fields, tags, grid, buffers)
    kind = tags[T_KIND]
    equation_of_state(kind, fields[rho_row], fields[F_P], fields[F_P_RHO2], prm)
    if prm.boundary_id == BOUNDARY_ADAMI:
        adami_wall_state(
            fields[F_X],
            fields[F_Y],
            fields[v_row],
            fields[v_row + 1],
            fields[rho_row],
            fields[F_P],
            fields[F_P_RHO2],
            fields[F_MASS],
            fields[F_VOLUME],
            fields[F_AX],
            fields[F_AY],
            fields[F_WVX],
            fields[F_WVY],
            kind,
            buffers.cell_start,
            grid,
            prm,
        )
        if faces.lines.shape[0] > 0:
            thin_body_states(
                fields[F_X],
                fields[F_Y],
                fields[v_row],
                fields[v_row + 1],
                fields[rho_row],
                fields[F_P],
                fields[F_P_RHO2],
                fields[F_MASS],
                fields[F_VOLUME],
                fields[F_WVX],
                fields[F_WVY],
                kind,
                tags[T_BODY],
                buffers.cell_start,
                grid,
                prm,
                faces.lines,
                faces.rho,
                faces.p_rho2,
                faces.wvx,
                faces.wvy,
            )
    else:
        dynamic_wall_state(fields[v_row], fields[v_row + 1], fields[F_WVX], fields[F_WVY], kind)
    lmat = fields[F_L11 : F_L22 + 1]
    if prm.correction_id != CORRECTION_NONE:
        kernel_correction_matrices(
            fields[F_X],
            fields[F_Y],
            fields[rho_row],
            fields[F_MASS],
            kind,
            fields[F_X_SORT],
            fields[F_Y_SORT],
            buffers.cell_start,
            grid,
            prm,
            lmat,
        )
    compute_rates(
        fields[F_X],
        fields[F_Y],
        fields[v_row],
        fields[v_row + 1],
        fields[rho_row],
        fields[F_P_RHO2],
        fields[F_MASS],
        fields[F_WVX],
        fields[F_WVY],
        kind,
        lmat,
        fields[F_X_SORT],
        fields[F_Y_SORT],
        buffers.cell_start,
        buffers.stripes,
        buffers.n_stripes[0],
        buffers.n_stripes[2] == 1,
        buffers.pair_j,
        buffers.n_pairs,
        grid,
        prm,
        fields[F_AX],
        fields[F_AY],
        fields[F_DRHO],
        tags[T_BODY],
        faces,
    )
