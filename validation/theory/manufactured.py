"""Manufactured solutions of a walled channel: exact fields for code verification of the wall conditions.

The method of manufactured solutions (Roache 2002, "Code verification by the method of manufactured
solutions", J. Fluids Eng. 124, 4-10; Salari & Knupp 2000, SAND2000-1444) takes smooth fields, computes the
residual they leave in the governing equations, and adds that residual to the solver as a source term, so
that the fields solve the forced equations exactly and the solver's error against them converges at the
order of its discretisation. Negi & Ramachandran (2022), "How to train your solver: verification of
boundary conditions for smoothed particle hydrodynamics", Phys. Fluids 34, 117125 (arXiv:2208.10848), choose
the fields so that they satisfy a boundary condition exactly: the error near the wall is then the wall
model's, and its order is measured like the bulk's.

The solutions (``SOLUTIONS``): a channel periodic in x over L (k = 2 pi / L) with walls at y = 0 and y = H,
no gravity, and the steady stream function psi = U sin(kx) f(y),

    u = U sin(kx) f'(y),   v = -U k cos(kx) f(y),   p = P_b + P (pi / H)^2 sin^2(kx) f(y)^2,   rho = rho(p),

rho(p) the inverse of the case's EOS and P_b >= 0 a background pressure (the walls' own).
``no_slip_channel``: f = (1 - cos(2 pi y / H)) H / (2 pi), so that u = v = 0 and dp/dy = 0 on both walls
(the Adami no-slip wall). ``free_slip_channel``: f = sin(pi y / H) H / pi, so that v = 0, du/dy = 0 and
dp/dy = 0 on both walls (the free-slip wall). The source terms that the reference solver adds
(``reference_solver.sources``, where the formulas are derived and used) are the residuals

    S_rho = rho_t + u . grad rho + rho div v   (zero: div v = 0 and p is a function of psi),
    S_u = u . grad u + p_x / rho - nu [lap u + (grad rho . grad u) / rho],
    S_v = u . grad v + p_y / rho - nu [lap v + (grad rho . grad v) / rho],

the viscous bracket being the continuum form (1 / rho) div(rho nu grad v) of Morris, Fox & Zhu's (1997)
laminar term. These functions evaluate the same compiled formulas, so that the fields a check compares with
and the sources the solver adds are one implementation (tests/theory/test_manufactured.py differentiates the
fields by finite differences and recovers the sources).

>>> sp = parameters("no_slip_channel", velocity=1.0, pressure=50.0, background=0.0, length=1.0, height=1.0,
...                 rho0=1000.0, c0=20.0, eos="tait", eos_p1=7.0, eos_p2=0.0, viscosity=0.01)
>>> u, v = velocity(np.array([0.25, 0.25]), np.array([0.0, 0.25]), 0.0, sp)
>>> [round(float(a), 12) for a in u], [round(float(a), 12) for a in v]
([0.0, 1.0], [-0.0, -0.0])
>>> round(float(pressure(np.array([0.25]), np.array([0.5]), 0.0, sp)[0]), 9)
50.0
"""

from __future__ import annotations

import math

import numpy as np

from reference_solver.eos import EOS_IDS
from reference_solver.sources import SOURCE_IDS, SourceParams, channel_fields_at, source_terms_at

SOLUTIONS: dict[str, str] = {
    "no_slip_channel": "channel between no-slip walls: u = v = 0 and dp/dy = 0 at y = 0 and y = H",
    "free_slip_channel": "channel between free-slip walls: v = 0, du/dy = 0 and dp/dy = 0 at y = 0 and y = H",
}
"""The manufactured solutions by name, with the wall condition each satisfies exactly."""

WALL_SLIP: dict[str, str] = {"no_slip_channel": "no_slip", "free_slip_channel": "free_slip"}
"""The Adami wall condition (``numerics.wall_slip``) each solution verifies."""

assert set(SOLUTIONS) == set(SOURCE_IDS) == set(WALL_SLIP)


def parameters(
    name: str,
    *,
    velocity: float,
    pressure: float,
    background: float,
    length: float,
    height: float,
    rho0: float,
    c0: float,
    eos: str,
    eos_p1: float,
    eos_p2: float,
    viscosity: float,
) -> SourceParams:
    """The compiled formulas' parameters of the solution ``name``: U [m/s], P and P_b [Pa], the period L
    [m], the width H [m], the EOS (rho0 [kg/m^3], c0 [m/s], its name and two parameters) and nu [m^2/s]."""
    if name not in SOURCE_IDS:
        raise ValueError(f"unknown manufactured solution {name!r}; known: {', '.join(SOURCE_IDS)}")
    return SourceParams(
        kind=SOURCE_IDS[name],
        velocity=float(velocity),
        wavenumber=2.0 * math.pi / float(length),
        height=float(height),
        pressure=float(pressure),
        background=float(background),
        rho0=float(rho0),
        c0=float(c0),
        eos_id=EOS_IDS[eos],
        eos_p1=float(eos_p1),
        eos_p2=float(eos_p2),
        nu=float(viscosity),
    )


def fields(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> np.ndarray:
    """All values of ``reference_solver.sources.channel_fields`` at the points (x, y) [m] and time t [s]:
    shape (16, n), rows u, v, p, rho, u_x, u_y, v_x, v_y, p_x, p_y, rho_x, rho_y, lap u, lap v, u_t, v_t."""
    x = np.ascontiguousarray(x, dtype=np.float64).ravel()
    y = np.ascontiguousarray(y, dtype=np.float64).ravel()
    return channel_fields_at(x, y, float(t), sp)


def velocity(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) [m/s] of the manufactured solution at the points (x, y) and time t."""
    values = fields(x, y, t, sp)
    return values[0], values[1]


def pressure(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> np.ndarray:
    """p [Pa] of the manufactured solution at the points (x, y) and time t."""
    return fields(x, y, t, sp)[2]


def density(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> np.ndarray:
    """rho = rho(p) [kg/m^3] of the manufactured solution (the EOS of ``sp`` inverted)."""
    return fields(x, y, t, sp)[3]


def sources(x: np.ndarray, y: np.ndarray, t: float, sp: SourceParams) -> np.ndarray:
    """(S_rho [kg/m^3/s], S_u, S_v [m/s^2]) at the points (x, y) and time t: shape (3, n), the terms the
    reference solver adds (``reference_solver.sources.source_terms``)."""
    x = np.ascontiguousarray(x, dtype=np.float64).ravel()
    y = np.ascontiguousarray(y, dtype=np.float64).ravel()
    return source_terms_at(x, y, float(t), sp)
