"""The WCSPH scheme: the ordered stages of one evaluation of the rates d v / dt and d rho / dt.

One evaluation, as the integrators call it, is

1. ``sort_particles`` (``reference_solver.pair_lists``): when a particle has moved half the cell skin
   since the last sort, cell index of every particle, counting sort, reorder all particle arrays by cell
   (``reference_solver.neighbours``), so that neighbours are contiguous in memory, and list each particle's
   half-stencil neighbours within the support plus the skin (``build_pair_lists``);
2. ``equation_of_state``: p = p(rho) for the fluid (and for dynamic-boundary walls);
3. wall state (``reference_solver.wall_states``): for ``"adami"`` walls, ``adami_wall_state`` extrapolates
   pressure, density and a no-slip or free-slip ghost velocity from the fluid onto every wall and body
   particle (Adami, Hu & Adams 2012); for
   ``"dynamic"`` walls (Crespo, Gomez-Gesteira & Dalrymple 2007) the wall particles keep their own,
   integrated density; then, with ``kernel_correction="bonet_lok"``, ``kernel_correction_matrices``
   (``reference_solver.kernel_correction``) gives every fluid particle its correction matrix L_i (Bonet &
   Lok 1999);
   with Adami walls, moving bodies then get one state per face (``thin_body_states``; the thin-body
   condition of ``reference_solver.thin_bodies``, which also cuts fluid pairs across a body and continues a
   thin body's lattice behind each face, ``virtual_layers``);
4. ``compute_rates`` (``reference_solver.pair_loop``, compiled for the run's configuration by
   ``reference_solver.loop_compiler``): ONE pass over the pairs that sums, each pair once
   for both of its particles (``reference_solver.pair_terms.pair_rates``, composed of the functions of
   ``reference_solver.equations``), the continuity equation, the symmetric
   pressure force, Monaghan's artificial viscosity, the optional laminar viscosity (Morris et al.'s
   Laplacian, or Monaghan's pairwise-radial form, ``SolverConfig.viscous_term``) and the optional
   delta-SPH density diffusion (the gradient terms with the pair's corrected gradient
   (L_i + L_j) / 2 grad W_ij when the correction is on), then adds gravity and the body force;
5. with a manufactured solution only, its source terms at every fluid particle, outside the pair loop
   (``reference_solver.sources.add_source_rates``; the integrators call it after this evaluation, with the
   evaluation's time, which this function does not know).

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

from collections.abc import Callable

import numpy as np
from numba import njit, prange

from .eos import pressure
from .kernel_correction import kernel_correction_matrices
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
    T_BODY,
    T_KIND,
)
from .neighbours import Grid
from .options import BOUNDARY_ADAMI, BOUNDARY_DYNAMIC, CORRECTION_NONE
from .pair_lists import SortBuffers, sort_particles
from .params import SchemeParams
from .thin_bodies import FaceStates
from .wall_states import adami_wall_state, dynamic_wall_state, thin_body_states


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
    pair_loop: Callable[..., None],
) -> None:
    """One full evaluation (stages 1-4) at the positions ``F_X``, ``F_Y``.

    ``v_row`` and ``rho_row`` name the rows holding the velocity (x row; y is the next row) and density at
    which the rates are evaluated: the integrator's predicted values (``F_AUX_VX``, ``F_AUX_RHO``) or the
    current ones (``F_VX``, ``F_RHO``). For walls those rows hold the prescribed velocity, and for Adami
    walls the density row receives the extrapolated wall density. ``faces`` holds the thin-body condition's
    body lines and per-face states (``reference_solver.thin_bodies``; no lines: off); ``pair_loop`` the
    run's stage 4, ``pair_loop.compute_rates`` compiled for its configuration
    (``loop_compiler.compiled_pair_loop``), which is called through its address, so that this function is
    compiled once for every configuration.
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
    pair_loop(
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
