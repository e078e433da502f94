"""The parts of a case file: fluid, geometry, probes, numerics and the dx ladders (pydantic models).

Every model rejects unknown keys and documents each field with its unit; SI units throughout (metres,
seconds, kilograms, pascals), lengths in the (x, y) plane, y up. :class:`validation.case.Case` assembles
them with the checks; this module knows nothing of checks or files.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Discriminator, Field, Tag, field_validator, model_validator

from validation.schema.expressions import ExpressionStr

Vec2 = tuple[float, float]


class StrictModel(BaseModel):
    """A frozen model that rejects unknown keys (the base of every part of a case)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


# --------------------------------------------------------------------------------------------- fluid


class TaitEOS(StrictModel):
    """Tait equation of state, p = B [(rho/rho0)^gamma - 1], B = rho0 c0^2 / gamma (Monaghan 1994)."""

    kind: Literal["tait"]
    gamma: float = Field(7.0, gt=1.0, description="Polytropic exponent [-]; 7 for water.")

    def solver_parameters(self) -> tuple[float, float]:
        """The reference solver's two EOS parameters (``reference_solver.eos``): (gamma, unused)."""
        return self.gamma, 0.0


class LinearEOS(StrictModel):
    """Linear equation of state, p = c0^2 (rho - rho0)."""

    kind: Literal["linear"]

    def solver_parameters(self) -> tuple[float, float]:
        """The reference solver's two EOS parameters (``reference_solver.eos``): both unused."""
        return 0.0, 0.0


class MieGruneisenEOS(StrictModel):
    """Mie-Gruneisen EOS with a linear Us-up Hugoniot (Us = c0 + s up), cold (no internal-energy term)."""

    kind: Literal["mie_gruneisen"]
    s: float = Field(gt=0.0, description="Slope of the linear Us-up Hugoniot [-] (water: about 1.79).")
    gamma0: float = Field(ge=0.0, description="Gruneisen coefficient Gamma0 [-] (water: about 1.65).")

    def solver_parameters(self) -> tuple[float, float]:
        """The reference solver's two EOS parameters (``reference_solver.eos``): (s, Gamma0)."""
        return self.s, self.gamma0


EOS = Annotated[TaitEOS | LinearEOS | MieGruneisenEOS, Field(discriminator="kind")]


class SoundSpeed(StrictModel):
    """The artificial sound speed: either ``c0`` directly, or ``factor`` x ``velocity_scale``.

    Weakly-compressible SPH keeps density variations near 1 % by choosing c0 about ten times the largest
    expected flow speed (Monaghan 1994); the Mach-style form states that choice explicitly.
    """

    c0: float | None = Field(None, gt=0.0, description="Sound speed c0 [m/s].")
    factor: float | None = Field(None, gt=1.0, description="c0 / velocity_scale [-] (about 10).")
    velocity_scale: float | None = Field(
        None, gt=0.0, description="Largest expected flow speed [m/s], e.g. sqrt(2 g H)."
    )
    velocity_scale_note: str = Field("", description="How velocity_scale was chosen (free text).")

    @model_validator(mode="after")
    def _one_form(self) -> SoundSpeed:
        direct = self.c0 is not None
        scaled = self.factor is not None or self.velocity_scale is not None
        if direct == scaled:
            raise ValueError("give either c0, or factor and velocity_scale (not both, not neither)")
        if scaled and (self.factor is None or self.velocity_scale is None):
            raise ValueError("factor and velocity_scale go together")
        return self

    @property
    def value(self) -> float:
        """The sound speed c0 [m/s]."""
        if self.c0 is not None:
            return self.c0
        assert self.factor is not None and self.velocity_scale is not None
        return self.factor * self.velocity_scale


class Fluid(StrictModel):
    rho0: float = Field(gt=0.0, description="Reference density rho0 [kg/m^3].")
    viscosity: float = Field(
        0.0, ge=0.0, description="Kinematic viscosity nu [m^2/s]; 0 for an inviscid run."
    )
    eos: EOS = Field(description="Equation of state.")
    sound_speed: SoundSpeed = Field(description="Artificial sound speed.")


# ------------------------------------------------------------------------------------------ geometry


class FluidBlock(StrictModel):
    """A rectangle of fluid, filled on a cell-centred lattice of the run's spacing dx.

    The lattice is that of the rectangle: particles at ``origin + (i + 1/2, j + 1/2) dx``. With an
    ``initial.eta`` entry for the block (:class:`InitialFields`) its top follows the free surface
    ``y = origin_y + height + eta(x)``: the lattice is extended upwards and a particle is kept where its cell
    centre lies below that surface, so each column holds the cells whose centres are under it (the column's
    volume is right to half a spacing). The fluid is at rest unless ``initial.vx`` / ``initial.vy`` say
    otherwise.
    """

    kind: Literal["fluid_block"]
    name: str = Field(description="Name of the part.")
    origin: Vec2 = Field(description="Bottom-left corner (x, y) [m].")
    size: Vec2 = Field(description="Width and height [m].")

    @field_validator("size")
    @classmethod
    def _positive(cls, v: Vec2) -> Vec2:
        if v[0] <= 0 or v[1] <= 0:
            raise ValueError("width and height must be positive")
        return v


class Tank(StrictModel):
    """An open-top tank: left wall, bottom and right wall, built of ``layers`` layers of wall particles."""

    kind: Literal["tank"]
    name: str = Field(description="Name of the part.")
    origin: Vec2 = Field(description="Inner bottom-left corner (x, y) [m].")
    size: Vec2 = Field(description="Inner width and wall height [m].")
    layers: int = Field(3, ge=1, le=8, description="Number of wall-particle layers [-].")

    @field_validator("size")
    @classmethod
    def _positive(cls, v: Vec2) -> Vec2:
        if v[0] <= 0 or v[1] <= 0:
            raise ValueError("width and height must be positive")
        return v


def _row_or_triple(schema: dict[str, Any]) -> None:
    """The JSON Schema of a motion row: the mapping, or the compact ``[t, dx, dy]`` that
    :meth:`MovingBody._compact_rows` turns into one."""
    mapping = {k: v for k, v in schema.items() if k not in ("title", "description")}
    triple = {
        "type": "array",
        "prefixItems": [{"type": "number", "minimum": 0.0}, {"type": "number"}, {"type": "number"}],
        "minItems": 3,
        "maxItems": 3,
    }
    head = {k: schema[k] for k in ("title", "description") if k in schema}
    schema.clear()
    schema.update(head, anyOf=[mapping, triple])


class MotionRow(StrictModel):
    """One row of a prescribed-motion table: a mapping ``{t, dx, dy}`` or the list ``[t, dx, dy]``."""

    model_config = ConfigDict(json_schema_extra=_row_or_triple)

    t: float = Field(ge=0.0, description="Time [s].")
    dx: float = Field(description="Displacement in x from the initial position [m].")
    dy: float = Field(description="Displacement in y from the initial position [m].")


def _motion_rows(v: Any) -> Any:
    """Accept the compact YAML form ``[t, dx, dy]`` for a motion row."""
    if isinstance(v, list | tuple):
        if len(v) != 3:
            raise ValueError("a motion row is [t, dx, dy]")
        return {"t": v[0], "dx": v[1], "dy": v[2]}
    return v


class MovingBody(StrictModel):
    """A rigid body of its own particle spacing whose displacement follows a table.

    The displacement is interpolated linearly between rows and held constant after the last row; before the
    first row it is that row's value. A width smaller than ``spacing`` gives a single column of particles.
    The particle solvers move the body along the moving average of that table over ``smoothing_window``
    (:meth:`path`), so that its velocity is continuous (``reference_solver.motion``).
    """

    #: The moving-average window is this fraction of the table's smallest interval.
    SMOOTHING_FRACTION: ClassVar[float] = 0.1

    kind: Literal["moving_body"]
    name: str = Field(description="Name of the part.")
    origin: Vec2 = Field(description="Bottom-left corner (x, y) at t = 0 [m].")
    size: Vec2 = Field(description="Width (thickness) and height [m].")
    spacing: float = Field(gt=0.0, description="The body's own particle spacing [m].")
    density: float = Field(gt=0.0, description="Material density [kg/m^3] (steel: 7850).")
    motion: list[Annotated[MotionRow, Field()]] = Field(
        default_factory=list, description="Rows (t [s], dx [m], dy [m]); empty for a fixed body."
    )

    @field_validator("motion", mode="before")
    @classmethod
    def _compact_rows(cls, v: Any) -> Any:
        if isinstance(v, list):
            return [_motion_rows(row) for row in v]
        return v

    @field_validator("size")
    @classmethod
    def _sizes(cls, v: Vec2) -> Vec2:
        if v[0] < 0 or v[1] <= 0:
            raise ValueError("width must be >= 0 and height positive")
        return v

    def displacement(self, t: float) -> tuple[float, float]:
        """Displacement (dx, dy) [m] at ``t`` [s]: the table read linearly, held outside its rows.

        >>> gate = MovingBody(kind="moving_body", name="g", origin=(1.0, 0.0), size=(0.0, 1.0), spacing=0.01,
        ...                   density=7850.0, motion=[[0.0, 0.0, 0.0], [1.0, 0.0, 0.5]])
        >>> gate.displacement(0.5), gate.displacement(2.0)
        ((0.0, 0.25), (0.0, 0.5))
        """
        if not self.motion:
            return 0.0, 0.0
        ts = [r.t for r in self.motion]
        return (
            float(np.interp(t, ts, [r.dx for r in self.motion])),
            float(np.interp(t, ts, [r.dy for r in self.motion])),
        )

    def smoothing_window(self) -> float:
        """Width tau [s] of the moving average the solvers move the body along: ``SMOOTHING_FRACTION`` of the
        table's smallest interval (1 s for a table of fewer than two rows, which does not move)."""
        if len(self.motion) < 2:
            return 1.0
        return self.SMOOTHING_FRACTION * float(np.min(np.diff([r.t for r in self.motion])))

    def path(self, t: float) -> tuple[float, float]:
        """The displacement (dx, dy) [m] the body follows at ``t`` [s]: the table's displacement D averaged
        over [t - tau/2, t + tau/2], tau = ``smoothing_window()``. It equals D wherever D is linear over the
        whole window and rounds each row's corner by at most tau |jump of slope| / 8
        (``reference_solver.motion``, which computes the same path from running integrals; here the average is
        the trapezoidal rule over the window's ends and the rows inside it, exact for a piecewise-linear D).

        >>> gate = MovingBody(kind="moving_body", name="g", origin=(1.0, 0.0), size=(0.0, 1.0), spacing=0.01,
        ...                   density=7850.0, motion=[[0.0, 0.0, 0.0], [1.0, 0.0, 1.0]])
        >>> [round(v, 12) for v in gate.path(0.0) + gate.path(0.5) + gate.path(1.0)]
        [0.0, 0.0125, 0.0, 0.5, 0.0, 0.9875]
        """
        if len(self.motion) < 2:
            return self.displacement(t)
        tau = self.smoothing_window()
        lo, hi = t - 0.5 * tau, t + 0.5 * tau
        rows = [r.t for r in self.motion if lo < r.t < hi]
        s = np.array([lo, *rows, hi])
        d = np.array([self.displacement(float(v)) for v in s])
        return (
            float(np.sum(0.5 * (d[1:, 0] + d[:-1, 0]) * np.diff(s)) / tau),
            float(np.sum(0.5 * (d[1:, 1] + d[:-1, 1]) * np.diff(s)) / tau),
        )


class Plate(StrictModel):
    """A flat horizontal wall: ``layers`` rows of wall particles on the solid side of the surface ``y``.

    The particles sit at ``x_min + (i + 1/2) dx`` for x_min <= x <= x_max and at ``y -/+ (k + 1/2) dx``
    (``side: below``: the solid is below ``y`` and the fluid above it; ``side: above``: the other way round).
    Across a periodic x-direction the plate should span the whole period box, so that its rows tile the seam.
    """

    kind: Literal["plate"]
    name: str = Field(description="Name of the part.")
    y: float = Field(description="Height of the wall surface [m] (where the fluid meets the wall).")
    x_range: Vec2 = Field(description="(x_min, x_max) of the plate [m].")
    side: Literal["below", "above"] = Field(
        description="Where the solid is: 'below' the surface (a floor) or 'above' it (a lid)."
    )
    layers: int | None = Field(
        None,
        ge=1,
        le=32,
        description=(
            "Number of wall-particle layers [-]; default: enough to cover the kernel support at every dx "
            "(ceil(support / dx), which grows along a growing-h/dx ladder)."
        ),
    )

    @field_validator("x_range")
    @classmethod
    def _ordered(cls, v: Vec2) -> Vec2:
        if v[1] <= v[0]:
            raise ValueError("x_range must be (x_min, x_max) with x_max > x_min")
        return v


Part = Annotated[FluidBlock | Tank | MovingBody | Plate, Field(discriminator="kind")]


# ------------------------------------------------------------------------------------- domain, initial


Axis = Literal["x", "y"]


class DomainBox(StrictModel):
    """The case's domain box, and the directions in which it is periodic.

    ``box: [x_min, x_max, y_min, y_max]`` [m]. Along a periodic axis the box is the period: a particle that
    leaves one side enters the other, and neighbours are found across the seam. Along an axis that is not
    periodic the box is the region a fluid particle may not leave (a run's health check), which the run
    widens by its wall layers and two kernel supports. A case without tanks (a periodic box, a free drop)
    needs a box.
    """

    box: tuple[float, float, float, float] | None = Field(
        None, description="(x_min, x_max, y_min, y_max) [m]."
    )
    periodic: list[Axis] = Field(default_factory=list, description="Periodic axes: [], [x], [y] or [x, y].")

    @model_validator(mode="after")
    def _box(self) -> DomainBox:
        if self.periodic and self.box is None:
            raise ValueError(f"periodic in {', '.join(self.periodic)} needs the period box: give domain.box")
        if len(set(self.periodic)) != len(self.periodic):
            raise ValueError("periodic: an axis is named twice")
        if self.box is not None:
            x0, x1, y0, y1 = self.box
            if not (x1 > x0 and y1 > y0):
                raise ValueError("box must be [x_min, x_max, y_min, y_max] with x_max > x_min, y_max > y_min")
        return self

    def is_periodic(self, axis: Axis) -> bool:
        return axis in self.periodic


class InitialFields(StrictModel):
    """Initial fields: expressions of x, y and the case's named ``constants``
    (:mod:`validation.schema.expressions`).

    Each is evaluated at the fluid particles' initial positions, at t = 0 (the names x and y; t is not a
    variable here). Left out, a velocity is zero and the pressure is the solver's own initial state (the
    hydrostatic one below the local free surface). ``pressure`` [Pa] is converted to the initial density by
    the inverse of the case's equation of state (``reference_solver.eos.density_from_pressure``); it is the
    whole pressure (hydrostatic part included, if any). ``eta`` maps a fluid block's name to its free-surface
    elevation eta(x) [m] above the block's flat top (see :class:`FluidBlock` for the filling rule).
    """

    vx: ExpressionStr | None = Field(None, description="Initial x-velocity u(x, y) [m/s].")
    vy: ExpressionStr | None = Field(None, description="Initial y-velocity v(x, y) [m/s].")
    pressure: ExpressionStr | None = Field(None, description="Initial pressure p(x, y) [Pa].")
    eta: dict[str, ExpressionStr] = Field(
        default_factory=dict, description="Fluid block name -> free-surface elevation eta(x) [m]."
    )

    #: The variables each field may use.
    VARIABLES: ClassVar[dict[str, tuple[str, ...]]] = {
        "vx": ("x", "y"),
        "vy": ("x", "y"),
        "pressure": ("x", "y"),
        "eta": ("x",),
    }


# ---------------------------------------------------------------------------------------------- probes


class Gauge(StrictModel):
    name: str = Field(description="Gauge name.")
    x: float = Field(description="Position [m] at which the water level is measured.")


class PointProbe(StrictModel):
    name: str = Field(description="Probe name.")
    x: float = Field(description="x [m].")
    y: float = Field(description="y [m].")


class Tracked(StrictModel):
    name: str = Field(description="Name of the tracked particle.")
    x: float = Field(description="x [m] at t = 0; the nearest fluid particle is tracked.")
    y: float = Field(description="y [m] at t = 0.")


class Region(StrictModel):
    name: str = Field(description="Region name.")
    x_min: float = Field(description="Left bound [m].")
    x_max: float = Field(description="Right bound [m].")

    @model_validator(mode="after")
    def _ordered(self) -> Region:
        if self.x_max <= self.x_min:
            raise ValueError("x_max must exceed x_min")
        return self


GlobalQuantity = Literal[
    "kinetic_energy", "potential_energy", "mass", "momentum_x", "momentum_y", "front_position"
]


class Probes(StrictModel):
    output_dt: float = Field(gt=0.0, description="Sampling interval of all time series [s].")
    gauges: list[Gauge] = Field(default_factory=list, description="Water-level gauges.")
    points: list[PointProbe] = Field(default_factory=list, description="Velocity/pressure probes.")
    tracked: list[Tracked] = Field(default_factory=list, description="Tracked fluid particles.")
    regions: list[Region] = Field(default_factory=list, description="Regions for fluid volume.")
    global_quantities: list[GlobalQuantity] = Field(
        default_factory=lambda: ["kinetic_energy", "potential_energy", "mass"],
        description="Integral quantities to record.",
    )
    snapshot_times: list[float] = Field(
        default_factory=list, description="Times [s] at which whole-field snapshots are written."
    )
    snapshot_interval: float | None = Field(
        None, gt=0.0, description="Also a snapshot every this many seconds from t = 0 [s] (for ParaView)."
    )

    def snapshot_schedule(self, t_end: float) -> list[float]:
        """The snapshot times [s] up to ``t_end``: ``snapshot_times`` and the ``snapshot_interval`` multiples.

        Sorted, with times closer than 1e-9 s (relative to ``t_end``) merged. A run cut short of a requested
        snapshot (``--t-end`` before it) still writes its end state: ``t_end`` joins the schedule.

        >>> Probes(output_dt=0.1, snapshot_times=[0.25, 0.2], snapshot_interval=0.1).snapshot_schedule(0.3)
        [0.0, 0.1, 0.2, 0.25, 0.3]
        >>> Probes(output_dt=0.1, snapshot_times=[0.0, 1.0, 2.0]).snapshot_schedule(1.5)
        [0.0, 1.0, 1.5]
        """
        eps = 1e-9 * max(t_end, 1.0)
        times = [t for t in self.snapshot_times if t <= t_end]
        if any(t > t_end + eps for t in self.snapshot_times):
            times.append(t_end)
        if self.snapshot_interval is not None:
            n = math.floor(t_end / self.snapshot_interval + 1e-9)
            times += [min(round(k * self.snapshot_interval, 12), t_end) for k in range(n + 1)]
        merged: list[float] = []
        for t in sorted(times):
            if not merged or t - merged[-1] > eps:
                merged.append(t)
        return merged


# -------------------------------------------------------------------------------------------- numerics


class DeltaSPH(StrictModel):
    kind: Literal["none", "molteni", "fourtakas"] = Field(
        "molteni",
        description="Density diffusion: Molteni & Colagrossi 2009, or Fourtakas et al. 2019.",
    )
    coefficient: float = Field(0.1, ge=0.0, le=1.0, description="delta [-] (0.1 usual).")


class Shifting(StrictModel):
    """Particle shifting after each position update (``reference_solver.shifting``).

    ``sun2017``: the delta+-SPH shift of Sun et al. (2017, Comput. Methods Appl. Mech. Engrg. 315, 25),
    delta r = -A h U dt sum_j V_j [1 + 0.2 (W_ij / W(dx))^4] grad W_ij, positions only. It has no free-surface
    limiter, so a case may use it only where the fluid fills its box (periodic sides or plates).
    """

    kind: Literal["none", "sun2017"] = Field("none", description="Shifting scheme: none, or Sun et al. 2017.")
    coefficient: float = Field(
        4.0, gt=0.0, le=16.0, description="A in the diffusion coefficient D = A h U dt [-] (Sun et al.: 4)."
    )
    max_fraction: float = Field(
        0.1, gt=0.0, le=0.5, description="Cap of one step's shift, as a fraction of dx [-]."
    )


class SteadyStop(StrictModel):
    """Stop once the kinetic energy stays below ``ke_fraction`` of its peak for ``window`` seconds."""

    ke_fraction: float = Field(gt=0.0, lt=1.0, description="Fraction of the peak kinetic energy [-].")
    window: float = Field(gt=0.0, description="Time the energy must stay below it [s].")


class Health(StrictModel):
    density_band: float = Field(
        0.1, gt=0.0, lt=1.0, description="Allowed |rho/rho0 - 1| before a particle counts as unhealthy [-]."
    )
    density_fraction: float = Field(
        0.01, gt=0.0, le=1.0, description="Fraction of unhealthy fluid particles that stops the run [-]."
    )
    dt_floor: float = Field(1e-7, gt=0.0, description="Smallest acceptable time step [s].")


class PositionPerturbation(StrictModel):
    """One ensemble member's perturbation of the initial fluid positions (set by the ensemble runs)."""

    member: int = Field(ge=1, description="Member number k >= 1, the seed of its perturbation.")
    amplitude: float = Field(
        gt=0.0, le=1e-3, description="Largest displacement of a coordinate, in units of dx [-]."
    )


class Numerics(StrictModel):
    """Numerical defaults; a solver may override any of them (and must record what it used)."""

    dx: float = Field(gt=0.0, description="Default particle spacing / cell size [m].")
    h_over_dx: float = Field(1.3, gt=0.5, le=4.0, description="Smoothing length h / dx [-].")
    kernel: Literal["cubic_spline", "wendland_c2", "quintic_spline"] = Field(
        "wendland_c2", description="Smoothing kernel."
    )
    integrator: Literal["symplectic", "verlet"] = Field("symplectic", description="Time integrator.")
    cfl: float = Field(0.25, gt=0.0, le=1.0, description="CFL number for dt = cfl h / (c0 + |v|max) [-].")
    alpha: float = Field(0.02, ge=0.0, le=1.0, description="Artificial viscosity alpha [-].")
    beta: float = Field(0.0, ge=0.0, le=2.0, description="Artificial viscosity beta [-].")
    delta_sph: DeltaSPH = Field(default_factory=DeltaSPH, description="Density diffusion.")
    boundary: Literal["dynamic", "adami"] = Field("adami", description="Wall boundary condition.")
    wall_slip: Literal["no_slip", "free_slip"] = Field(
        "no_slip",
        description=(
            "Velocity the walls impose on the fluid (Adami et al. 2012's ghost velocity): 'no_slip' mirrors "
            "the whole velocity, 'free_slip' only the normal component."
        ),
    )
    kernel_correction: Literal["none", "bonet_lok"] = Field(
        "none", description="Kernel-gradient correction: none, or Bonet & Lok (1999)."
    )
    viscous_term: Literal["morris", "monaghan_cleary"] = Field(
        "morris",
        description=(
            "Discretisation of the laminar viscosity (fluid.viscosity): 'morris', the Laplacian of Morris, "
            "Fox & Zhu (1997), or 'monaghan_cleary', the pairwise-radial form of Monaghan (2005), which "
            "dissipates 2 mu e:e also at a free surface."
        ),
    )
    shifting: Shifting = Field(
        default_factory=Shifting, description="Particle shifting (default none; no free surface allowed)."
    )
    steady_stop: SteadyStop | None = Field(None, description="Optional steady-state stop.")
    health: Health = Field(default_factory=Health, description="Run health thresholds.")
    perturbation: PositionPerturbation | None = Field(
        None,
        description=(
            "An ensemble member's seeded perturbation of the initial fluid positions (set by the ensemble "
            "runs of `ensemble:`, validation/schema/ensemble.py; none in a case file's own numerics)."
        ),
    )


class NightlySolver(StrictModel):
    """A solver that runs a case in the nightly only, for its cost (``convergence.nightly_solvers``)."""

    dx: list[float] = Field(
        min_length=1, description="Spacings [m] it runs at: a subset of the nightly ladder `nightly`."
    )
    timeout_s: float | None = Field(
        None, gt=0.0, description="Wall-clock limit of one of its runs [s] (default: the nightly's own)."
    )
    reason: str = Field(
        min_length=10, description="Why it is kept out of `make validate` (its cost); printed in the report."
    )


class CappedLadder(StrictModel):
    """A solver that runs the case's default ladder only down to a spacing, for its cost
    (``convergence.capped_solvers``); the nightly runs it on the whole ladder."""

    finest_dx: float = Field(gt=0.0, description="The finest dx [m] of the default ladder it runs.")
    reason: str = Field(
        min_length=10, description="Why its finer rungs are left out of `make validate` (in the report)."
    )


class GrowingH(StrictModel):
    """h proportional to dx^beta along the ladder (0 < beta < 1): h / dx grows as dx falls.

    Quinlan, Basa & Lastiwka (2006), Int. J. Numer. Meth. Engng 66, 2064-2085: at fixed h / dx the
    particle discretisation error reaches a floor independent of h; it vanishes only as the number of
    neighbours grows, which h ~ dx^beta with beta < 1 makes it do.
    """

    growing: float = Field(gt=0.0, lt=1.0, description="The exponent beta of h ~ dx^beta [-].")


def _h_rule_tag(v: Any) -> str:
    return "h_fixed" if isinstance(v, str) else "h_growing"


#: ``fixed`` or ``{growing: beta}`` (tagged so that an error names one form, not both).
HRule = Annotated[
    Annotated[Literal["fixed"], Tag("h_fixed")] | Annotated[GrowingH, Tag("h_growing")],
    Discriminator(_h_rule_tag),
]


class ParameterLadders(StrictModel):
    """Ladders in the time step and the sound speed at one fixed dx, apart from the dx ladder.

    With dt ~ h / c0 tied to dx, a time-integration or compressibility error falls with dx and could hide
    behind the spatial one; at fixed dx these ladders show each on its own. Each list holds the factors on
    the case's ``numerics.cfl`` (so on dt) or on its c0, the first 1 (the case's own run at ``dx``).
    """

    dx: float = Field(
        gt=0.0, description="Spacing of every run of these ladders [m], a rung of the default ladder."
    )
    time_step: list[float] = Field(
        default_factory=list,
        description="Factors on numerics.cfl (so on dt) [-], e.g. [1, 0.5, 0.25]; the first is 1.",
    )
    sound_speed: list[float] = Field(
        default_factory=list, description="Factors on the sound speed c0 [-], e.g. [1, 2, 4]; the first is 1."
    )

    @field_validator("time_step", "sound_speed")
    @classmethod
    def _from_the_case_run(cls, v: list[float]) -> list[float]:
        if v and (len(v) < 3 or v[0] != 1.0 or any(f <= 0.0 for f in v) or len(set(v)) != len(v)):
            raise ValueError("three or more distinct positive factors, the first 1 (the case's own run)")
        return v


class Convergence(StrictModel):
    """The dx ladders and the h/dx rule along them.

    ``h_rule: fixed`` keeps h = h_over_dx dx at every dx; ``h_rule: {growing: beta}`` keeps
    h = h_over_dx dx0 (dx / dx0)^beta, dx0 the case's default ``numerics.dx``, so h / dx =
    h_over_dx (dx / dx0)^(beta - 1) (:meth:`h_over_dx_at`). Every run records the h it used.
    """

    default: list[float] = Field(description="dx ladder [m] of `make validate` (ratio 2).")
    nightly: list[float] = Field(default_factory=list, description="dx ladder [m] of the nightly.")
    nightly_solvers: dict[str, NightlySolver] = Field(
        default_factory=dict,
        description=(
            "Solvers that run this case only in the nightly (`sphval nightly`), each at its own spacings "
            "of the nightly ladder; `make validate` leaves them out and the report says so."
        ),
    )

    capped_solvers: dict[str, CappedLadder] = Field(
        default_factory=dict,
        description=(
            "Solvers that run the default ladder (`make validate`) only down to a spacing of it, for their "
            "cost; the nightly runs them on the whole nightly ladder."
        ),
    )

    h_rule: HRule = Field(
        "fixed", description="How h follows dx along the ladders: 'fixed' h/dx, or {growing: beta}."
    )
    parameters: ParameterLadders | None = Field(
        None, description="Time-step and sound-speed ladders at one fixed dx (run by `make validate`)."
    )

    def h_over_dx_at(self, dx: float, numerics: Numerics) -> float:
        """h / dx [-] of a run at spacing ``dx`` under the ladder's rule (``numerics`` at the default dx).

        >>> n = Numerics(dx=0.02, h_over_dx=1.3)
        >>> Convergence(default=[0.04, 0.02, 0.01]).h_over_dx_at(0.01, n)
        1.3
        >>> round(Convergence(default=[0.04, 0.02, 0.01], h_rule={"growing": 0.5}).h_over_dx_at(0.01, n), 6)
        1.838478
        """
        if isinstance(self.h_rule, GrowingH):
            return numerics.h_over_dx * (dx / numerics.dx) ** (self.h_rule.growing - 1.0)
        return numerics.h_over_dx

    def h_rule_label(self) -> str:
        """``fixed`` or ``growing(beta)``: the rule as recorded with each run and convergence row."""
        return f"growing({self.h_rule.growing:g})" if isinstance(self.h_rule, GrowingH) else "fixed"

    @field_validator("default", "nightly")
    @classmethod
    def _ratio_two(cls, v: list[float]) -> list[float]:
        if any(d <= 0 for d in v):
            raise ValueError("every dx must be positive")
        s = sorted(v, reverse=True)
        for a, b in zip(s, s[1:], strict=False):
            if abs(a / b - 2.0) > 0.02:
                raise ValueError(f"refinement ratio must be 2 (found {a} -> {b})")
        return s

    @model_validator(mode="after")
    def _capped_solvers_on_the_ladder(self) -> Convergence:
        for solver, entry in self.capped_solvers.items():
            if not any(math.isclose(entry.finest_dx, x, rel_tol=1e-9) for x in self.default):
                raise ValueError(
                    f"capped_solvers.{solver}.finest_dx: {entry.finest_dx:g} not on the default ladder "
                    f"{', '.join(f'{x:g}' for x in self.default)}"
                )
        return self

    @model_validator(mode="after")
    def _parameters_on_the_ladder(self) -> Convergence:
        if self.parameters is not None and not any(
            math.isclose(self.parameters.dx, d, rel_tol=1e-9) for d in self.default
        ):
            raise ValueError(f"parameters.dx: {self.parameters.dx:g} is not a rung of the default ladder")
        return self

    @model_validator(mode="after")
    def _nightly_solvers_on_the_ladder(self) -> Convergence:
        ladder = self.nightly or self.default
        for solver, entry in self.nightly_solvers.items():
            off = [d for d in entry.dx if not any(math.isclose(d, x, rel_tol=1e-9) for x in ladder)]
            if off:
                raise ValueError(
                    f"nightly_solvers.{solver}.dx: {', '.join(f'{d:g}' for d in off)} not on the nightly "
                    f"ladder {', '.join(f'{x:g}' for x in ladder)}"
                )
        return self
