# ruff: noqa: ANN001 - PySPH equations name their arguments by convention (d_idx, s_idx, ...)
"""The case as PySPH sees it: which numerics the PySPH adapter maps and which it refuses, the particle arrays
built from the suite's own lattice, the equations of the scheme and the periodic domain.

:mod:`validation.solvers.pysph_adapter` runs what this module builds; the mapping of each option to PySPH's
equations is documented there.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from reference_solver.eos import EOS_IDS, hydrostatic_density
from reference_solver.initial_state import hydrostatic_depth
from reference_solver.kernels import KERNEL_RADIUS
from validation.case import Case, Numerics
from validation.solvers.base import SolverUnavailable, no_source_term
from validation.solvers.reference_sph import h_over_dx

UNAVAILABLE = "PySPH is not installed: pip install -e .[peers]"

FLUID, WALL, BODY = 0, 1, 2
"""Particle kinds of the results format (fluid, fixed wall, moving body)."""

try:
    from pysph.sph.equation import Equation as _PySPHEquation
except ImportError:  # PySPH absent: the adapter reports itself unavailable
    _PySPHEquation = object

KERNELS = {"cubic_spline": "CubicSpline", "wendland_c2": "WendlandQuintic", "quintic_spline": "QuinticSpline"}
"""Case kernel -> PySPH kernel class. PySPH's ``WendlandQuintic`` is the Wendland C2 function
(1 - q/2)^4 (2q + 1) with alpha_2 = 7 / (4 pi h^2), the reference solver's ``wendland_c2``."""


class PositionRate(_PySPHEquation):
    """dr/dt = v: the position rate that PySPH's ``WCSPHStep`` integrates (XSPH with epsilon = 0).

    A PySPH equation (its source is translated by PySPH into compiled code, so it must live at module level).
    """

    def loop(self, d_idx, d_ax, d_ay, d_az, d_u, d_v, d_w) -> None:
        d_ax[d_idx] = d_u[d_idx]
        d_ay[d_idx] = d_v[d_idx]
        d_az[d_idx] = d_w[d_idx]


MAPPED_NUMERICS = frozenset(
    {
        "dx",
        "h_over_dx",
        "kernel",
        "integrator",
        "cfl",
        "alpha",
        "beta",
        "delta_sph",
        "boundary",
        "wall_slip",
        "kernel_correction",
        "steady_stop",
        "health",
    }
)
"""The ``numerics`` fields this adapter maps onto PySPH (or states as a difference). Any other field (an
option added to the schema later, such as particle shifting) is refused by :func:`unsupported` unless it
keeps its default, so that the adapter never silently runs without it."""


def unsupported(case: Case, numerics: Numerics) -> str:
    """Why this adapter cannot run ``case`` with ``numerics`` ("" when it can); pure, needs no PySPH.

    >>> from validation.case import CASES_DIR, load_case
    >>> case = load_case(CASES_DIR / "poiseuille.yaml")
    >>> unsupported(case, case.numerics)
    ''
    >>> unsupported(case, case.numerics.model_copy(update={"kernel_correction": "bonet_lok"}))[:40]
    'numerics.kernel_correction = bonet_lok: '
    """
    if case.manufactured is not None:
        return no_source_term("the PySPH adapter")
    if case.fluid.eos.kind != "tait":
        return "the PySPH adapter models the Tait equation of state only"
    if numerics.kernel_correction != "none":
        return (
            f"numerics.kernel_correction = {numerics.kernel_correction}: the PySPH adapter has no "
            "kernel-gradient correction (Bonet & Lok 1999)"
        )
    has_walls = bool(case.tanks or case.plates or case.moving_bodies)
    viscous = case.fluid.viscosity > 0.0 or numerics.alpha > 0.0
    if has_walls and viscous and numerics.wall_slip == "free_slip":
        # without a viscous term (nu = 0, alpha = 0) the slip condition acts nowhere, in either solver
        return (
            "numerics.wall_slip = free_slip: the PySPH adapter's walls are no-slip (Adami et al. 2012's "
            "ghost velocity 2 v_w - <v_f> in the laminar term, the wall's own velocity in the artificial "
            "viscosity)"
        )
    for name, spec in type(numerics).model_fields.items():
        if name in MAPPED_NUMERICS:
            continue
        value = getattr(numerics, name)
        if value != spec.get_default(call_default_factory=True):
            return f"numerics.{name} = {value!r}: not mapped onto PySPH by this adapter"
    return ""


def differences(case: Case, numerics: Numerics) -> list[str]:
    """Every known difference between this PySPH run and the reference solver's run of ``case``."""
    nu = case.fluid.viscosity
    has_walls = bool(case.tanks or case.plates or case.moving_bodies)
    out = [
        "time integration: PySPH EPEC predictor-corrector (WCSPHStep, 2 rate evaluations per step) "
        f"instead of the reference's {numerics.integrator} integrator (1 evaluation per step)",
        "time step: PySPH's adaptive dt = cfl min(h / max(c0 + |h v.r / r^2|), sqrt(h / |a|max)"
        + (", h / dt_visc) with dt_visc = 8 cfl nu / h" if nu > 0.0 else ")")
        + f", cfl = {numerics.cfl:g} (the reference: cfl h / (c0 + |v|max), 0.25 sqrt(h / |a|max)"
        + (", 0.125 h^2 / nu)" if nu > 0.0 else ")"),
    ]
    if has_walls:
        out += [
            "wall density: PySPH's SolidWallPressureBC sets rho_w = rho0 (1 + p_w / (rho0 c0^2)) (linear "
            "inverse EOS) instead of the Tait inverse",
            "wall pressure: not clipped at zero (the reference takes max(p_w, 0))",
        ]
    if numerics.alpha > 0.0:
        if has_walls:
            out.append(
                "artificial viscosity at walls: PySPH's MomentumEquation uses the wall particles' own "
                "velocity, not the no-slip ghost velocity 2 v_w - <v_f> of Adami et al. (2012)"
            )
        out.append(
            "sound speed in the artificial viscosity: the mean of the particles' Tait sound speeds "
            "c0 (rho/rho0)^((gamma-1)/2)" + (" (c0 at walls)" if has_walls else "")
        )
    if nu > 0.0:
        out.append(
            "laminar viscosity between fluid particles: PySPH's LaminarViscosity, 4 m_j nu / (rho_i + "
            "rho_j), instead of Morris et al. (1997)'s m_j nu (rho_i + rho_j) / (rho_i rho_j): equal at "
            "rho_i = rho_j, the reference's larger by a factor 1 + (rho_i - rho_j)^2 / (4 rho_i rho_j)"
        )
        if has_walls:
            out.append(
                "laminar viscosity from walls: PySPH's SolidWallNoSlipBC (Adami et al. 2013, eq. 8: "
                "(vol_i^2 + vol_w^2) / m_i with the harmonic mean of rho nu) with the same no-slip ghost "
                "velocity, instead of the reference's Morris et al. (1997) term: equal at equal masses and "
                "densities; at equal masses PySPH's is larger by a factor 1 + (rho_i - rho_w)^2 / (rho_i + "
                "rho_w)^2"
            )
    kind = numerics.delta_sph.kind
    if kind == "fourtakas":
        out.append(
            "density diffusion: Molteni & Colagrossi (2009) (PySPH's ContinuityEquationDeltaSPH without the "
            "renormalised gradient) instead of Fourtakas et al. (2019): PySPH has no hydrostatic correction"
        )
    if numerics.boundary == "dynamic":
        out.append(
            "walls: Adami et al. (2012) wall pressure instead of the case's dynamic boundary particles"
        )
    if case.gravity > 0.0 and case.initial.pressure is None:
        out.append(
            "hydrostatic start: the Tait inverse of p = rho0 g d with masses rho0 dx^2 (the reference: its "
            "compressible hydrostatic density, masses rho dx^2)"
        )
    if case.periodic("x") or case.periodic("y"):
        out.append(
            "periodic seams: PySPH's DomainManager ghost copies (refreshed after each stage) instead of the "
            "reference's minimum-image pairs (the same pairs and distances)"
        )
    if case.moving_bodies:
        out.append(
            "moving body: positions, velocities and accelerations set from the reference's smoothed table "
            "path at every integrator stage; no check for fluid particles crossing the body"
        )
    if numerics.steady_stop is not None:
        out.append("no steady-state stop: the PySPH run goes on to its end time")
    out.append(
        "health checks: non-finite state, dt below the floor and fluid leaving the domain only (no density "
        "band check)"
    )
    return out


def smoothing_length(case: Case, numerics: Numerics, dx: float) -> float:
    """Smoothing length [m] at ``dx``: the ladder's h rule, as the reference solver's run uses."""

    return h_over_dx(case, numerics, dx) * dx


def n_real(pa: Any) -> int:
    """Number of real (not periodic-ghost) particles of a PySPH array; PySPH keeps them first."""
    return int(getattr(pa, "num_real_particles", len(pa.x)))


def real_values(pa: Any, name: str) -> np.ndarray:
    """Property ``name`` of the real particles of ``pa`` (float64)."""
    return np.asarray(getattr(pa, name), dtype=np.float64)[: n_real(pa)]


def import_pysph() -> Any:
    try:
        import pysph
    except ImportError as exc:
        raise SolverUnavailable(UNAVAILABLE) from exc
    return pysph


def particle_arrays(case: Case, numerics: Numerics, dx: float, setup: Any) -> tuple[list[Any], np.ndarray]:
    """PySPH particle arrays ``fluid``, ``walls`` and one per body, in the reference solver's order.

    The fluid starts with the case's initial velocity and, where the case gives an initial pressure, with
    its density and masses rho dx^2 (``FluidParticles.rho``, as the reference solver); otherwise at the
    hydrostatic density of its depth with masses rho0 dx^2.
    """
    from pysph.base.utils import get_particle_array

    rho0, c0 = case.fluid.rho0, case.c0
    h = smoothing_length(case, numerics, dx)
    gamma = case.fluid.eos.gamma
    xs = [setup.fluid.x] + ([setup.walls.x] if setup.walls is not None else [])
    ys = [setup.fluid.y] + ([setup.walls.y] if setup.walls is not None else [])
    kinds = [np.full(setup.fluid.x.size, FLUID)]
    if setup.walls is not None:
        kinds.append(np.full(setup.walls.x.size, WALL))
    for body in setup.bodies:
        xs.append(body.x)
        ys.append(body.y)
        kinds.append(np.full(body.x.size, BODY))
    x_all, y_all, kind = np.concatenate(xs), np.concatenate(ys), np.concatenate(kinds)
    depth = hydrostatic_depth(x_all, y_all, kind, dx, KERNEL_RADIUS[numerics.kernel] * h)
    rho_all = hydrostatic_density(depth, rho0, c0, case.gravity, EOS_IDS["tait"], gamma, 0.0)
    n_fluid = setup.fluid.x.size
    mass_all = np.concatenate([np.full(n_fluid, rho0 * dx**2)] + [np.full(x.size, 0.0) for x in xs[1:]])
    if setup.fluid.rho is not None:
        rho_all[:n_fluid] = setup.fluid.rho
        mass_all[:n_fluid] = setup.fluid.rho * dx**2
    p_all = rho0 * case.gravity * depth
    common = ["cs", "wij", "arho", "ax", "ay", "az", "x0", "y0", "z0", "u0", "v0", "w0", "rho0"]
    common += ["dt_cfl", "dt_force", "V"]
    wall_props = ["uf", "vf", "wf", "ug", "vg", "wg"]
    arrays = []
    start = 0
    names = ["fluid"] + (["walls"] if setup.walls is not None else []) + [b.name for b in setup.bodies]
    spacings = [dx] + ([dx] if setup.walls is not None else []) + [b.spacing for b in setup.bodies]
    for name, x, y, spacing in zip(names, xs, ys, spacings, strict=True):
        sl = slice(start, start + x.size)
        is_fluid = name == "fluid"
        pa = get_particle_array(
            name=name,
            x=x,
            y=y,
            u=setup.fluid.vx if is_fluid else np.zeros(x.size),
            v=setup.fluid.vy if is_fluid else np.zeros(x.size),
            m=mass_all[sl] if is_fluid else np.full(x.size, rho0 * spacing**2),
            h=np.full(x.size, h),
            rho=rho_all[sl],
            p=p_all[sl],
            additional_props=common + ([] if is_fluid else wall_props),
        )
        pa.add_property("gradrho", stride=3)
        pa.cs[:] = c0
        if is_fluid and case.fluid.viscosity > 0.0:
            # PySPH's viscous step is cfl h / max(dt_visc): a constant 8 cfl nu / h makes it 0.125 h^2 / nu
            pa.add_property("dt_visc")
            pa.dt_visc[:] = 8.0 * numerics.cfl * case.fluid.viscosity / h
        arrays.append(pa)
        start += x.size
    return arrays, kind


def scheme_equations(case: Case, numerics: Numerics, solids: list[str]) -> list[Any]:
    """The ordered PySPH groups of one rate evaluation (the module docstring's steps 1 to 3)."""
    from pysph.sph.basic_equations import ContinuityEquation
    from pysph.sph.equation import Group
    from pysph.sph.wc.basic import ContinuityEquationDeltaSPH, MomentumEquation, TaitEOS
    from pysph.sph.wc.transport_velocity import (
        SetWallVelocity,
        SolidWallNoSlipBC,
        SolidWallPressureBC,
        VolumeFromMassDensity,
    )
    from pysph.sph.wc.viscosity import LaminarViscosity

    rho0, c0 = case.fluid.rho0, case.c0
    gamma = case.fluid.eos.gamma
    nu = case.fluid.viscosity
    gx, gy = case.body_force[0], case.body_force[1] - case.gravity
    first = [
        TaitEOS(dest="fluid", sources=None, rho0=rho0, c0=c0, gamma=gamma),
        PositionRate(dest="fluid", sources=None),
    ]
    if nu > 0.0 and solids:
        first.append(VolumeFromMassDensity(dest="fluid", sources=None))
    # Groups are named: PySPH otherwise numbers them from a process-wide counter, so that every run in one
    # process generated new source and compiled it again (about 2 minutes a run on this machine).
    # real=False: periodic ghosts get their own pressure (and wall state) from their own densities.
    groups = [Group(equations=first, real=False, name="fluid_state")]
    if solids:
        groups.append(
            Group(
                equations=[
                    SolidWallPressureBC(
                        dest=s, sources=["fluid"], rho0=rho0, p0=rho0 * c0 * c0, b=1.0, gx=gx, gy=gy
                    )
                    for s in solids
                ],
                real=False,
                name="wall_pressure",
            )
        )
        if nu > 0.0:
            # A group of its own: SetWallVelocity and SolidWallPressureBC both sum into the walls' wij.
            wall_velocity = [SetWallVelocity(dest=s, sources=["fluid"]) for s in solids]
            wall_volume = [VolumeFromMassDensity(dest=s, sources=None) for s in solids]
            groups.append(Group(equations=wall_velocity + wall_volume, real=False, name="wall_velocity"))
    fluid_eqs = [ContinuityEquation(dest="fluid", sources=["fluid", *solids])]
    if numerics.delta_sph.kind != "none" and numerics.delta_sph.coefficient > 0.0:
        fluid_eqs.append(
            ContinuityEquationDeltaSPH(
                dest="fluid", sources=["fluid"], c0=c0, delta=numerics.delta_sph.coefficient
            )
        )
    fluid_eqs.append(
        MomentumEquation(
            dest="fluid",
            sources=["fluid", *solids],
            c0=c0,
            alpha=numerics.alpha,
            beta=numerics.beta,
            gx=gx,
            gy=gy,
        )
    )
    if nu > 0.0:
        fluid_eqs.append(LaminarViscosity(dest="fluid", sources=["fluid"], nu=nu, eta=0.01))
        if solids:
            fluid_eqs.append(SolidWallNoSlipBC(dest="fluid", sources=solids, nu=nu))
    groups.append(Group(equations=fluid_eqs, name="fluid_rates"))
    return groups


def domain_manager(case: Case) -> Any:
    """PySPH's periodic ``DomainManager`` over the case's box, or None for a case without periodic axes."""
    if not (case.periodic("x") or case.periodic("y")):
        return None
    from pysph.base.nnps import DomainManager

    x0, x1, y0, y1 = case.space.box
    return DomainManager(
        xmin=x0,
        xmax=x1,
        ymin=y0,
        ymax=y1,
        periodic_in_x=case.periodic("x"),
        periodic_in_y=case.periodic("y"),
    )


def body_array_sizes(sizes: list[int], kind: np.ndarray) -> list[int]:
    """Particle counts of the body arrays, in order, among arrays of ``sizes`` particles laid end to end in
    ``kind`` (``_particle_arrays``: the fluid, the walls, then one array per body in the setup's order).

    >>> body_array_sizes([2, 1, 3, 2], np.array([0, 0, 1, 2, 2, 2, 2, 2]))
    [3, 2]
    """
    starts = np.cumsum([0, *sizes])[:-1]
    return [n for s, n in zip(starts, sizes, strict=True) if n and np.all(kind[s : s + n] == BODY)]
