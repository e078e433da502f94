"""Manufactured solutions of the walled channel and the source terms that make them exact (stage 5).

The method of manufactured solutions (Roache 2002, J. Fluids Eng. 124, 4; Salari & Knupp 2000, Sandia report
SAND2000-1444) chooses smooth fields and adds to the equations the residual they leave, so that the fields
are an exact solution of the forced equations; an SPH error against them then has a known order. Negi &
Ramachandran (2022, "How to train your solver: verification of boundary conditions for smoothed particle
hydrodynamics", Phys. Fluids 34, 117125, arXiv:2208.10848) apply it to the wall conditions of WCSPH: the
fields satisfy the wall condition exactly, so that any error the wall model makes shows in the order.

The channel: periodic in x over L (k = 2 pi / L), walls at y = 0 and y = H, no gravity. Both solutions are
steady and built from a stream function psi = U sin(kx) f(y), with f' of unit amplitude:

    u = psi_y = U sin(kx) f'(y),   v = -psi_x = -U k cos(kx) f(y),   div v = 0,
    p = P_b + P (q psi / U)^2 = P_b + P q^2 sin^2(kx) f^2,   q = pi / H (f reaches 1 / q),   rho = rho(p),

with rho(p) the inverse of the EOS and P_b >= 0 a background pressure (the walls' own: with P_b > 0 the wall
density differs from rho0, which the wall mass rho_w V_w must follow).

``NO_SLIP_CHANNEL``: f = (1 - cos(a y)) / a, a = 2 pi / H: u = v = 0 and d p / d y = 0 on both walls, with
wall shear du/dy = U a sin(kx). ``FREE_SLIP_CHANNEL``: f = sin(q y) / q: v = 0, du/dy = 0 and dp/dy = 0 on
both walls, with slip u = +-U sin(kx). dp/dn = 0 is what the Adami wall pressure assumes without gravity
(Adami, Hu & Adams 2012, eq. 27 with g = a_w = 0); p >= P_b >= 0, because that wall pressure is clipped
at 0.

Because p is a function of psi alone and the flow is steady, u . grad p = 0 and D rho / D t = 0: the
continuity source vanishes and each particle's volume m / rho stays that of its lattice cell, which the SPH
sums take for granted (a non-zero S_rho would change rho without changing the particle's volume).

The equations the scheme approximates (``reference_solver.scheme``; the Morris, Fox & Zhu 1997 term is
(1 / rho) div(rho nu grad v), Cleary & Monaghan 1999), with the sources added:

    D rho / D t = -rho div v + S_rho,
    D v / D t = -grad p / rho + nu [lap v + (grad rho . grad) v / rho] + S_v,

so that the sources are the residuals of the fields (``wcsph_residuals``):

    S_rho = rho_t + u . grad rho + rho div v,
    S_u = u_t + u . grad u + p_x / rho - nu [lap u + (grad rho . grad u) / rho]   (likewise S_v).

``add_source_rates`` adds them to the rates of every fluid particle at its position after the pair loop, at
each rate evaluation (the integrators call it with the evaluation's time). A run without a manufactured
solution never calls it (``SourceParams.kind == SOURCE_NONE``), so its arithmetic is that of the scheme alone.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .eos import density_from_pressure, sound_speed_squared
from .layout import F_AX, F_AY, F_DRHO, F_X, F_Y, FLUID

SOURCE_NONE = 0
NO_SLIP_CHANNEL = 1
FREE_SLIP_CHANNEL = 2
SOURCE_IDS = {"no_slip_channel": NO_SLIP_CHANNEL, "free_slip_channel": FREE_SLIP_CHANNEL}
"""The manufactured solutions by name (the ``manufactured.solution`` of a case)."""

N_FIELDS = 16
"""Number of values ``channel_fields`` returns."""


class SourceParams(NamedTuple):
    """The manufactured solution of a run and its constants, in SI units (kind ``SOURCE_NONE``: none).

    The physical constants are the solution's, fixed by the case: a planted fault that changes the solver's
    viscosity or sound speed leaves them, so that the forced equations still have the solution."""

    kind: int
    velocity: float
    """U [m/s]."""
    wavenumber: float
    """k = 2 pi / L [1/m]."""
    height: float
    """H, the distance between the walls [m]."""
    pressure: float
    """P, the pressure amplitude [Pa]."""
    background: float
    """P_b, the background pressure [Pa]."""
    rho0: float
    c0: float
    eos_id: int
    eos_p1: float
    eos_p2: float
    nu: float
    """Kinematic viscosity [m^2/s]."""


NO_SOURCE = SourceParams(SOURCE_NONE, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0, 0.0, 0.0, 0.0)
"""The parameters of a run without a manufactured solution."""


@njit(cache=True, inline="always")
def channel_profile(kind: int, y: float, height: float) -> tuple[float, float, float, float]:
    """f(y) [m] and its derivatives f', f'' [1/m], f''' [1/m^2] of the solution ``kind`` (module docstring).

    No slip: f = (1 - cos a y) / a, f' = sin a y, f'' = a cos a y, f''' = -a^2 sin a y, a = 2 pi / H.
    Free slip: f = sin(q y) / q, f' = cos q y, f'' = -q sin q y, f''' = -q^2 cos q y, q = pi / H.

    >>> [round(v, 12) for v in channel_profile.py_func(NO_SLIP_CHANNEL, 0.0, 1.0)]
    [0.0, 0.0, 6.28318530718, -0.0]
    """
    if kind == NO_SLIP_CHANNEL:
        a = 2.0 * math.pi / height
        s = math.sin(a * y)
        c = math.cos(a * y)
        return (1.0 - c) / a, s, a * c, -a * a * s
    q = math.pi / height
    s = math.sin(q * y)
    c = math.cos(q * y)
    return s / q, c, -q * s, -q * q * c


@njit(cache=True)
def channel_fields(x: float, y: float, t: float, sp: SourceParams) -> tuple:
    """The manufactured fields at (x, y, t) and the derivatives the residuals need (module docstring):

    (u, v, p, rho, u_x, u_y, v_x, v_y, p_x, p_y, rho_x, rho_y, lap u, lap v, u_t, v_t) in SI units, with
    grad rho = grad p / c^2(rho) (``eos.sound_speed_squared``), rho = rho(p) (``eos.density_from_pressure``).
    The fields are steady (u_t = v_t = 0); t is their argument all the same.

    >>> sp = SourceParams(NO_SLIP_CHANNEL, 1.0, 2 * math.pi, 1.0, 100.0, 0.0, 1000.0, 20.0, 0, 7.0, 0.0, 0.01)
    >>> [round(v, 6) for v in channel_fields.py_func(0.25, 0.25, 0.0, sp)[:4]]
    [1.0, -0.0, 25.0, 1000.062488]
    """
    f, f1, f2, f3 = channel_profile(sp.kind, y, sp.height)
    k = sp.wavenumber
    u0 = sp.velocity
    sx = math.sin(k * x)
    cx = math.cos(k * x)
    q2 = (math.pi / sp.height) ** 2
    u = u0 * sx * f1
    v = -u0 * k * cx * f
    u_x = u0 * k * cx * f1
    u_y = u0 * sx * f2
    v_x = u0 * k * k * sx * f
    v_y = -u0 * k * cx * f1
    lap_u = u0 * sx * (f3 - k * k * f1)
    lap_v = -u0 * k * cx * (f2 - k * k * f)
    p = sp.background + sp.pressure * q2 * sx * sx * f * f
    p_x = 2.0 * sp.pressure * q2 * k * sx * cx * f * f
    p_y = 2.0 * sp.pressure * q2 * sx * sx * f * f1
    rho = density_from_pressure(sp.eos_id, p, sp.rho0, sp.c0, sp.eos_p1, sp.eos_p2)
    c2 = sound_speed_squared(sp.eos_id, rho, sp.rho0, sp.c0, sp.eos_p1, sp.eos_p2)
    return (u, v, p, rho, u_x, u_y, v_x, v_y, p_x, p_y, p_x / c2, p_y / c2, lap_u, lap_v, 0.0, 0.0)


@njit(cache=True, inline="always")
def wcsph_residuals(fields: tuple, rho_t: float, nu: float) -> tuple[float, float, float]:
    """(S_rho [kg/m^3/s], S_u, S_v [m/s^2]): the residuals of the fields of ``channel_fields`` in the
    equations the scheme approximates (module docstring), rho_t the density's time derivative:

        S_rho = rho_t + u . grad rho + rho div v,
        S_u = u_t + u . grad u + p_x / rho - nu [lap u + (grad rho . grad u) / rho]   (likewise S_v).
    """
    u, v, _, rho, u_x, u_y, v_x, v_y, p_x, p_y, rho_x, rho_y, lap_u, lap_v, u_t, v_t = fields
    s_rho = rho_t + u * rho_x + v * rho_y + rho * (u_x + v_y)
    s_u = u_t + u * u_x + v * u_y + p_x / rho - nu * (lap_u + (rho_x * u_x + rho_y * u_y) / rho)
    s_v = v_t + u * v_x + v * v_y + p_y / rho - nu * (lap_v + (rho_x * v_x + rho_y * v_y) / rho)
    return s_rho, s_u, s_v


@njit(cache=True)
def source_terms(x: float, y: float, t: float, sp: SourceParams) -> tuple[float, float, float]:
    """(S_rho, S_u, S_v) of the manufactured solution ``sp`` at (x, y, t) (``wcsph_residuals``; the fields
    are steady, so rho_t = 0).

    >>> sp = SourceParams(FREE_SLIP_CHANNEL, 1.0, 2 * math.pi, 1.0, 100.0, 0.0, 1e3, 20.0, 0, 7.0, 0.0, 0.01)
    >>> s_rho, s_u, s_v = source_terms.py_func(0.1, 0.3, 0.0, sp)
    >>> abs(s_rho) < 1e-12
    True
    """
    return wcsph_residuals(channel_fields(x, y, t, sp), 0.0, sp.nu)


@njit(cache=True, parallel=True)
def add_source_rates(fields: np.ndarray, kind: np.ndarray, t: float, sp: SourceParams) -> None:
    """Stage 5: d rho_i / dt += S_rho, d v_i / dt += (S_u, S_v) at every fluid particle's position (x_i, y_i)
    at time t (``source_terms``), after the pair loop has written the rates (module docstring)."""
    for i in prange(kind.size):
        if kind[i] == FLUID:
            s_rho, s_u, s_v = source_terms(fields[F_X, i], fields[F_Y, i], t, sp)
            fields[F_DRHO, i] += s_rho
            fields[F_AX, i] += s_u
            fields[F_AY, i] += s_v


@njit(cache=True)
def channel_fields_at(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> np.ndarray:
    """``channel_fields`` at every point (x[i], y[i]): shape (``N_FIELDS``, n)."""
    out = np.empty((N_FIELDS, x.size))
    for i in range(x.size):
        values = channel_fields(x[i], y[i], t, sp)
        for r in range(N_FIELDS):
            out[r, i] = values[r]
    return out


@njit(cache=True)
def source_terms_at(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> np.ndarray:
    """``source_terms`` at every point (x[i], y[i]): shape (3, n), rows S_rho, S_u, S_v."""
    out = np.empty((3, x.size))
    for i in range(x.size):
        out[0, i], out[1, i], out[2, i] = source_terms(x[i], y[i], t, sp)
    return out
