"""Stage 4 of a rate evaluation: the pair loop, which sums every pair's rates (``pair_terms.pair_rates``)
into both of its particles in one pass, race-free on any number of threads.

Notation as in ``reference_solver.equations``: i the particle of the outer loop, j its neighbour,
r_ij = r_i - r_j, v_ij = v_i - v_j.

Every function here is written over the run's ``variant`` (``reference_solver.variant.LoopVariant``) and
compiled per variant by ``reference_solver.loop_compiler``, which resolves every ``variant.<name>`` and every
branch on it before numba sees the code: the compiled loop has no branch or dispatch on the configuration.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from .layout import FLUID, WALL
from .neighbours import Grid, cell_coords, half_stencil, shifted_image
from .pair_lists import PAIRS_PER_PARTICLE
from .pair_terms import pair_rates
from .params import SchemeParams
from .thin_bodies import FaceStates, crossed_body, layer_shift, line_offset
from .variant import LoopVariant, compiled_per_variant


@compiled_per_variant(error_model="numpy")
def virtual_layers(
    variant: LoopVariant,
    i: int,
    j: int,
    x: np.ndarray,
    y: np.ndarray,
    vx: np.ndarray,
    vy: np.ndarray,
    rho: np.ndarray,
    p_rho2: np.ndarray,
    mass: np.ndarray,
    m_j: float,
    rho_j: float,
    p_rho2_j: float,
    ux_ij: float,
    uy_ij: float,
    sx: float,
    sy: float,
    prm: SchemeParams,
) -> tuple[float, float, float]:
    """Rates of the fluid particle i from the copies of body particle j shifted by k (sx, sy), k = 1, 2, ...,
    within the support (``reference_solver.thin_bodies``): each a wall particle with j's face mass ``m_j``
    (rho_j V_j), velocity and face state (``rho_j``, ``p_rho2_j``, viscous velocity difference ``ux_ij``,
    ``uy_ij``). Returns (d rho_i, dv_i (x, y))."""
    r2_max = (variant.kernel_radius * prm.h) ** 2
    drho_i = 0.0
    ax_i = 0.0
    ay_i = 0.0
    reach = math.sqrt(r2_max) / math.sqrt(sx * sx + sy * sy) + 1.0
    for k in range(1, int(reach) + 2):
        rx = x[i] - (x[j] + k * sx)
        ry = y[i] - (y[j] + k * sy)
        r2 = rx * rx + ry * ry
        if r2 >= r2_max:
            continue
        d_i, _, dvx_i, dvy_i, _, _ = pair_rates(
            variant, rx, ry, r2, vx[i] - vx[j], vy[i] - vy[j], ux_ij, uy_ij, rho[i], rho_j,
            max(p_rho2[i], prm.body_p_rho2_floor), p_rho2_j,
            mass[i], m_j, False, prm, 1.0, 0.0, 0.0, 1.0,
        )  # fmt: skip
        drho_i += d_i
        ax_i += dvx_i
        ay_i += dvy_i
    return drho_i, ax_i, ay_i


@compiled_per_variant(inline="always", error_model="numpy")
def pairs_in_range(
    variant: LoopVariant,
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
    exact-solution cases measure.

    A pair is seen from its fluid particle, a (i, or j when i is a wall or body particle), and its terms
    are evaluated by one call of ``pair_rates``: the compiler inlines the pair terms once per variant."""
    h = prm.h
    r2_max = (variant.kernel_radius * h) ** 2
    r2_min = 1e-12 * h * h
    lines = faces.lines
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
        rx = xi - x[j]
        ry = yi - y[j]
        if variant.periodic_x:
            rx = shifted_image(rx, period_x, variant.faults.seam_shift)
        if variant.periodic_y:
            ry = shifted_image(ry, period_y, variant.faults.seam_shift)
        r2 = rx * rx + ry * ry
        if r2 >= r2_max or r2 < r2_min:
            continue
        fluid_j = kind[j] == FLUID
        c11 = 1.0
        c12 = 0.0
        c21 = 0.0
        c22 = 1.0
        if variant.corrected:
            c11 = 0.5 * (lmat[0, i] + lmat[0, j])
            c12 = 0.5 * (lmat[1, i] + lmat[1, j])
            c21 = 0.5 * (lmat[2, i] + lmat[2, j])
            c22 = 0.5 * (lmat[3, i] + lmat[3, j])
        if fluid_i:
            rho_j = rho[j]
            p_rho2_j = p_rho2[j]
            m_j = mass[j]
            if fluid_j:
                if variant.thin and crossed_body(lines, xi, yi, x[j], y[j]) >= 0:
                    continue
                ux = vx[i] - vx[j]
                uy = vy[i] - vy[j]
            else:
                if variant.thin and kind[j] != WALL and line_offset(lines, body[j], xi, yi) >= 0.0:
                    rho_j = faces.rho[j]
                    p_rho2_j = faces.p_rho2[j]
                    ux = vx[i] - faces.wvx[j]
                    uy = vy[i] - faces.wvy[j]
                else:
                    ux = vx[i] - wvx[j]
                    uy = vy[i] - wvy[j]
                if variant.thin and kind[j] != WALL:
                    sx, sy = layer_shift(lines, body[j], xi, yi)
                    if sx != 0.0 or sy != 0.0:
                        d, dvx, dvy = virtual_layers(
                            variant,
                            i,
                            j,
                            x,
                            y,
                            vx,
                            vy,
                            rho,
                            p_rho2,
                            mass,
                            m_j,
                            rho_j,
                            p_rho2_j,
                            ux,
                            uy,
                            sx,
                            sy,
                            prm,
                        )
                        drho_i += d
                        ax_i += dvx
                        ay_i += dvy
            p_rho2_i = p_rho2[i]
            if variant.thin and not fluid_j and kind[j] != WALL:
                p_rho2_i = max(p_rho2_i, prm.body_p_rho2_floor)
            # the pair from the fluid i: a = i, b = j
            rx_ab, ry_ab, vx_ab, vy_ab = rx, ry, vx[i] - vx[j], vy[i] - vy[j]
            rho_a, rho_b, p_rho2_a, p_rho2_b = rho[i], rho_j, p_rho2_i, p_rho2_j
            m_a, m_b, fluid_b = mass[i], m_j, fluid_j
        elif fluid_j:  # i a wall or body particle: pair_rates sees the pair from the fluid j, r_ji = -r_ij
            rho_i = rho[i]
            p_rho2_i = p_rho2[i]
            m_i = mass[i]
            ux = vx[j] - wvx[i]
            uy = vy[j] - wvy[i]
            p_rho2_j = p_rho2[j]
            if variant.thin and kind[i] != WALL:
                p_rho2_j = max(p_rho2_j, prm.body_p_rho2_floor)
                if line_offset(lines, body[i], x[j], y[j]) >= 0.0:
                    rho_i = faces.rho[i]
                    p_rho2_i = faces.p_rho2[i]
                    ux = vx[j] - faces.wvx[i]
                    uy = vy[j] - faces.wvy[i]
                sx, sy = layer_shift(lines, body[i], x[j], y[j])
                if sx != 0.0 or sy != 0.0:
                    d, dvx, dvy = virtual_layers(
                        variant,
                        j,
                        i,
                        x,
                        y,
                        vx,
                        vy,
                        rho,
                        p_rho2,
                        mass,
                        m_i,
                        rho_i,
                        p_rho2_i,
                        ux,
                        uy,
                        sx,
                        sy,
                        prm,
                    )
                    ax[j] += dvx
                    ay[j] += dvy
                    drho[j] += d
            # the pair from the fluid j: a = j, b = i
            rx_ab, ry_ab, vx_ab, vy_ab = -rx, -ry, vx[j] - vx[i], vy[j] - vy[i]
            rho_a, rho_b, p_rho2_a, p_rho2_b = rho[j], rho_i, p_rho2_j, p_rho2_i
            m_a, m_b, fluid_b = mass[j], m_i, False
        else:  # two wall or body particles
            continue
        # One evaluation of the pair terms for both orientations: one copy of pair_rates for the compiler.
        d_a, d_b, dvx_a, dvy_a, dvx_b, dvy_b = pair_rates(
            variant, rx_ab, ry_ab, r2, vx_ab, vy_ab, ux, uy, rho_a, rho_b, p_rho2_a, p_rho2_b, m_a, m_b,
            fluid_b, prm, c11, c12, c21, c22,
        )  # fmt: skip
        if fluid_i:
            drho_i += d_a
            ax_i += dvx_a
            ay_i += dvy_a
            if fluid_j:
                ax[j] += dvx_b
                ay[j] += dvy_b
                drho[j] += d_b
            elif variant.dynamic:
                drho[j] += d_b
        else:
            ax[j] += dvx_a
            ay[j] += dvy_a
            drho[j] += d_a
            if variant.dynamic:
                drho_i += d_b
    return drho_i, ax_i, ay_i


@compiled_per_variant(parallel=True, error_model="numpy")
def compute_rates(
    variant: LoopVariant,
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
                # Two call sites, ``listed`` a constant in each: one site with a run-time ``listed`` is
                # about 10 % slower per step and compiles no faster.
                if listed:
                    base = i * PAIRS_PER_PARTICLE
                    d_i, ax_i, ay_i = pairs_in_range(
                        variant, i, base, base + n_pairs[i], True, pair_j, x, y, vx, vy, rho, p_rho2, mass,
                        wvx, wvy, kind, lmat, prm, grid.period_x, grid.period_y, ax, ay, drho, body, faces,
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
                                variant, i, begin, end, False, pair_j, x, y, vx, vy, rho, p_rho2, mass, wvx,
                                wvy, kind, lmat, prm, grid.period_x, grid.period_y, ax, ay, drho, body, faces,
                            )  # fmt: skip
                            d_i += d
                            ax_i += dvx
                            ay_i += dvy
                drho[i] += d_i
                if kind[i] == FLUID:
                    ax[i] += ax_i
                    ay[i] += ay_i
