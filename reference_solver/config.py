"""Plain configuration objects of the reference solver: what to simulate, how, and what to record.

Everything the solver needs arrives through these dataclasses and numpy arrays; the solver reads no file and
knows no case format (the adapters in ``validation/`` build these objects from a case). SI units throughout:
lengths in m, times in s, densities in kg/m^3, pressures in Pa, velocities in m/s.

Three groups:

* the particles: ``FluidParticles``, ``WallParticles``, ``MovingBody``, gathered in a ``Setup``;
* the numerical method and its stopping rules: ``SolverConfig``;
* the quantities sampled at every output time: ``Probes``.

Besides the free-surface flows of the validation cases, the objects describe the exact-solution problems of
code verification (docs/code_verification.md): a body force besides gravity and zero gravity
(``SolverConfig.body_force``, ``gravity=(0, 0)``), initial velocities and densities from the case
(``FluidParticles.vx``, ``vy``, ``rho``), periodic boxes (``SolverConfig.periodic`` over ``domain``),
free-slip Adami walls (``wall_slip``), the Bonet & Lok kernel-gradient correction
(``kernel_correction``) and the source terms of a manufactured solution (``SolverConfig.manufactured``,
``reference_solver.sources``). Each defaults to the solver as it was, bit for bit.

Names are checked when the objects are built, so that a typo fails before any compilation:

>>> SolverConfig(dx=0.02, c0=17.0, t_end=1.0, output_dt=0.01, boundary="ghost")
Traceback (most recent call last):
...
ValueError: boundary must be one of ('dynamic', 'adami'), not 'ghost'
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .kernels import KERNEL_RADIUS
from .options import OPTIONS, option_id
from .sources import SOURCE_IDS


def _as_float_array(name: str, values: object) -> np.ndarray:
    array = np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel())
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


@dataclass
class FluidParticles:
    """Fluid particles at t = 0.

    Parameters
    ----------
    x, y : numpy.ndarray
        Positions [m], shape (n,).
    vx, vy : numpy.ndarray, optional
        Initial velocities [m/s], shape (n,); zero when omitted.
    rho : numpy.ndarray, optional
        Initial densities [kg/m^3], shape (n,), positive. When given they are used as they are (no
        hydrostatic start for the fluid, whatever ``SolverConfig.hydrostatic_init`` says) and a particle's
        mass is rho dx^dim, so that its volume m / rho is the lattice's dx^dim. Omitted: the hydrostatic start
        (or rho0) of ``reference_solver.initial_state``.
    """

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray | None = None
    vy: np.ndarray | None = None
    rho: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.x = _as_float_array("fluid x", self.x)
        self.y = _as_float_array("fluid y", self.y)
        n = self.x.size
        self.vx = np.zeros(n) if self.vx is None else _as_float_array("fluid vx", self.vx)
        self.vy = np.zeros(n) if self.vy is None else _as_float_array("fluid vy", self.vy)
        if not (self.y.size == self.vx.size == self.vy.size == n):
            raise ValueError("fluid x, y, vx, vy must have the same length")
        if self.rho is not None:
            self.rho = _as_float_array("fluid rho", self.rho)
            if self.rho.size != n:
                raise ValueError("fluid rho must have the same length as fluid x")
            if not np.all(self.rho > 0.0):
                raise ValueError("fluid rho must be positive")


@dataclass
class WallParticles:
    """Fixed wall particles (several layers, at the fluid spacing ``dx``).

    Parameters
    ----------
    x, y : numpy.ndarray
        Positions [m], shape (n,).
    """

    x: np.ndarray
    y: np.ndarray

    def __post_init__(self) -> None:
        self.x = _as_float_array("wall x", self.x)
        self.y = _as_float_array("wall y", self.y)
        if self.x.size != self.y.size:
            raise ValueError("wall x and y must have the same length")


@dataclass
class MovingBody:
    """A rigid body whose particles follow a prescribed displacement table (e.g. a sluice gate).

    The displacement (dx(t), dy(t)) of every particle from its position at t = 0 is the table interpolated
    linearly, held at the first row before ``motion_t[0]`` and at the last row after ``motion_t[-1]``. The
    solver uses a moving average of that piecewise-linear curve over a window of ``smoothing_time`` (see
    ``reference_solver.motion``), so that velocity and acceleration are the exact derivatives of the position.

    Parameters
    ----------
    name : str
        Name used in messages (e.g. ``"gate"``).
    x, y : numpy.ndarray
        Particle positions at zero displacement [m].
    motion_t : numpy.ndarray
        Table times [s], strictly increasing.
    motion_dx, motion_dy : numpy.ndarray
        Displacements at the table times [m].
    spacing : float
        Particle spacing of the body [m]; a particle's mass is rho0 spacing^dim.
    smoothing_time : float, optional
        Width of the moving-average window [s]; default: a tenth of the smallest table interval (1 s for a
        one-row table, which does not move). Set it for measured, noisy tables: the acceleration imposed on
        the fluid scales as (velocity jump) / smoothing_time.
    """

    name: str
    x: np.ndarray
    y: np.ndarray
    motion_t: np.ndarray
    motion_dx: np.ndarray
    motion_dy: np.ndarray
    spacing: float
    smoothing_time: float | None = None

    def __post_init__(self) -> None:
        self.x = _as_float_array(f"body {self.name!r} x", self.x)
        self.y = _as_float_array(f"body {self.name!r} y", self.y)
        self.motion_t = _as_float_array(f"body {self.name!r} motion_t", self.motion_t)
        self.motion_dx = _as_float_array(f"body {self.name!r} motion_dx", self.motion_dx)
        self.motion_dy = _as_float_array(f"body {self.name!r} motion_dy", self.motion_dy)
        if self.x.size != self.y.size or self.x.size == 0:
            raise ValueError(f"body {self.name!r}: x and y must have the same, non-zero length")
        n_rows = self.motion_t.size
        if n_rows == 0 or self.motion_dx.size != n_rows or self.motion_dy.size != n_rows:
            raise ValueError(f"body {self.name!r}: motion_t, motion_dx, motion_dy must match, >= 1 row")
        if np.any(np.diff(self.motion_t) <= 0.0):
            raise ValueError(f"body {self.name!r}: motion_t must be strictly increasing")
        if not self.spacing > 0.0:
            raise ValueError(f"body {self.name!r}: spacing must be positive")
        if self.smoothing_time is None:
            self.smoothing_time = 0.1 * float(np.min(np.diff(self.motion_t))) if n_rows > 1 else 1.0
        if not self.smoothing_time > 0.0:
            raise ValueError(f"body {self.name!r}: smoothing_time must be positive")


@dataclass
class Setup:
    """All particles of a run at t = 0: fluid, fixed walls and moving bodies."""

    fluid: FluidParticles
    walls: WallParticles | None = None
    bodies: tuple[MovingBody, ...] = ()

    def __post_init__(self) -> None:
        self.bodies = tuple(self.bodies)
        names = [body.name for body in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"body names must be unique, got {names}")


@dataclass(frozen=True)
class ManufacturedSolution:
    """A manufactured solution whose source terms the run adds (``reference_solver.sources``).

    ``name`` is one of ``sources.SOURCE_IDS``; ``velocity`` U [m/s], ``pressure`` P and ``background``
    P_b [Pa], ``length`` the
    channel's period L [m] and ``height`` its width H [m] (walls at y = 0 and y = H). ``rho0`` [kg/m^3],
    ``c0`` [m/s], ``eos``, ``eos_p1``, ``eos_p2`` and ``viscosity`` nu [m^2/s] are the solution's own
    constants (its density is rho(p) by that EOS), set from the case: a planted fault of the solver's
    constants leaves them.
    """

    name: str
    velocity: float
    pressure: float
    background: float
    length: float
    height: float
    rho0: float
    c0: float
    eos: str
    eos_p1: float
    eos_p2: float
    viscosity: float

    def __post_init__(self) -> None:
        if self.name not in SOURCE_IDS:
            raise ValueError(f"manufactured solution must be one of {tuple(SOURCE_IDS)}, not {self.name!r}")
        option_id("eos", self.eos)
        for name in ("length", "height", "rho0", "c0"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"manufactured {name} must be positive and finite, not {value!r}")


class Faults(NamedTuple):
    """Planted defects that act inside the compiled code (``reference_solver.faults`` plants them).

    The defaults are the correct solver, at no cost: each switch is a factor of 1 or a shift of 0 applied
    where the quantity is used, so a run without faults is bit-for-bit the run of the unswitched code.
    Only Python can set them (``reference_solver.faults.plant_fault``); no case file reaches them.
    """

    name: str = "none"
    """Name of the planted defect (``reference_solver.faults.FAULTS``), for provenance."""
    gradient_factor: float = 1.0
    """Factor on the kernel gradient dW/dr in every pair term [-]."""
    pressure_one_side: bool = False
    """Pressure term (p_i + p_j) / rho_i^2 instead of p_i / rho_i^2 + p_j / rho_j^2."""
    wall_hydrostatic: float = 1.0
    """Factor on the (g - a_w) term of the Adami wall pressure [-]."""
    dt_factor: float = 1.0
    """Factor on the stable time step [-]."""
    motion_lag: float = 0.0
    """Delay of the moving bodies' prescribed motion [s]."""
    two_sided_bodies: bool = False
    """Adami walls: moving bodies without the thin-body condition (``reference_solver.thin_bodies``), each
    body particle's state averaged over the fluid of both faces and fluid interacting through the body."""
    wall_mass_rho0: bool = False
    """Adami walls: a fixed wall particle keeps the mass rho0 V_w instead of rho_w V_w
    (``wall_states.adami_wall_state``)."""
    free_slip_unmirrored: bool = False
    """Free-slip Adami walls: the ghost velocity <v_f> without its normal component reflected
    (``wall_states.free_slip_ghost_velocity`` skipped)."""
    viscous_factor: float = 1.0
    """Factor on the Morris laminar viscous term of every pair [-]."""
    kernel_factor: float = 1.0
    """Factor on the kernel W itself (its normalisation sigma) wherever the scheme evaluates W [-]."""
    mass_factor: float = 1.0
    """Factor on every fluid particle's mass at t = 0 [-]."""
    kick_factor: float = 1.0
    """Factor on the time step of the symplectic integrator's final half kick [-] (0: the kick lost)."""
    seam_shift: float = 0.0
    """Shift of the periodic image of a neighbour across the seam, added to the period in the pair loop's
    minimum image [m]."""


@dataclass
class SolverConfig:
    """Numerical method, physical constants and stopping rules of a run.

    Parameters
    ----------
    dx : float
        Initial fluid particle spacing [m]; a fluid particle's mass is rho0 dx^dim.
    c0 : float
        Artificial sound speed at rho0 [m/s] (weakly compressible: about 10 times the fastest flow speed).
    t_end : float
        End time [s].
    output_dt : float
        Interval between samples of the time series [s].
    dim : int
        Dimension; only 2 is implemented.
    h_over_dx : float
        Smoothing length over spacing; h = h_over_dx dx.
    kernel : str
        A name of ``reference_solver.kernels.KERNEL_IDS`` (every named option is listed in
        ``reference_solver.options.OPTIONS``).
    rho0 : float
        Reference density [kg/m^3].
    eos : str
        A name of ``reference_solver.eos.EOS_IDS``.
    eos_p1, eos_p2 : float
        EOS parameters: (gamma, unused) for Tait, unused for linear, (s, Gamma0) for Mie-Gruneisen.
    gravity : tuple of float
        Gravitational acceleration (gx, gy) [m/s^2]; (0, 0) is allowed (the start is then at rho0).
    body_force : tuple of float
        A further body acceleration (fx, fy) [m/s^2] acting on every fluid particle besides gravity, e.g. the
        driving force of Poiseuille flow (Morris, Fox & Zhu 1997, sec. 5.1). It enters wherever gravity
        enters the momentum balance: the fluid's acceleration and the (g + f - a_w) term of the Adami wall
        pressure. It does not enter the hydrostatic start, the Fourtakas term or the potential energy, which
        use gravity alone.
    alpha, beta : float
        Monaghan (1992) artificial-viscosity coefficients [-].
    viscosity : float
        Kinematic viscosity nu [m^2/s] of the laminar term; 0 switches it off.
    viscous_term : str
        The laminar term's discretisation: ``"morris"`` (the Laplacian of Morris, Fox & Zhu 1997, eq. 8) or
        ``"monaghan_cleary"`` (the pairwise-radial form of Monaghan 2005, section 6.3, with the constant
        2 (d + 2)), whose energy dissipation is 2 mu e:e pair by pair, also where the kernel is truncated at
        a free surface (``equations.monaghan_cleary_viscosity``).
    delta_sph : str
        Density diffusion: ``"none"``, ``"molteni"`` or ``"fourtakas"``.
    delta_coefficient : float
        The delta of delta-SPH [-].
    boundary : str
        ``"dynamic"`` (Crespo et al. 2007) or ``"adami"`` (Adami et al. 2012).
    wall_slip : str
        Viscous condition of Adami walls: ``"no_slip"`` (ghost velocity 2 v_w - <v_f>) or ``"free_slip"``
        (ghost velocity <v_f>, the fluid's own: no viscous shear across the wall); see
        ``wall_states.adami_wall_state``. Free slip needs ``boundary="adami"``.
    kernel_correction : str
        ``"none"`` or ``"bonet_lok"``: the first-order kernel-gradient correction of Bonet & Lok (1999) in the
        gradient terms of the pair loop (``kernel_correction.kernel_correction_matrices``).
    shifting : str
        ``"none"`` or ``"sun2017"``: after each position update every fluid particle is shifted towards a
        uniform distribution by the delta+-SPH shift of Sun et al. (2017), positions only
        (``reference_solver.shifting``). No free-surface limiter: for fluid that fills a periodic or walled
        box.
    shifting_coefficient : float
        A in the shift's diffusion coefficient D = A h U dt [-] (Sun et al. 2017: 4).
    shifting_max_fraction : float
        Cap of one step's shift as a fraction of dx [-].
    integrator : str
        ``"symplectic"`` (kick-drift-kick) or ``"verlet"``.
    cfl : float
        Courant number of the acoustic condition dt <= cfl h / (c0 + |v|max).
    verlet_euler_interval : int
        Every this many steps the Verlet integrator takes an Euler step (Monaghan 1989 suggests ~50).
    hydrostatic_init : bool
        Start fluid (and wall) particles at the hydrostatic density below the local free surface.
    snapshot_times : tuple of float
        Times at which full particle snapshots are stored [s].
    domain : tuple of float, optional
        (x_min, x_max, y_min, y_max) [m]; a fluid particle outside stops the run. Default: the bounding box
        of all particles at t = 0, widened by half its size on each side. Required when ``periodic``.
    periodic : tuple of bool
        Periodic in x, in y: the domain's side in that direction is one period L (x_max - x_min or
        y_max - y_min), fluid particles leaving through one side enter through the other, and neighbours are
        found across the seam at their minimum-image distance (``reference_solver.neighbours.Grid``). The
        period must hold at least 3 cells of the support radius R (1 + ``neighbours.CELL_SKIN``); wall
        particles must lie inside the domain in a periodic direction; moving bodies are not wrapped.
    density_band : tuple of float
        (low, high) bounds of rho / rho0 for the health check.
    density_band_fraction : float
        The run stops when more than this fraction of fluid particles is outside ``density_band``.
    dt_floor : float
        The run stops when the time step falls below this value [s].
    steady_ke_fraction : float, optional
        Steady-state stop: the run ends when the kinetic energy has stayed below this fraction of its peak
        for ``steady_window`` seconds; ``None`` switches the stop off.
    steady_window : float
        Length of the steady-state window [s].
    n_threads : int, optional
        Number of numba threads; default: numba's default.
    faults : Faults
        Planted defects for the sensitivity study (``reference_solver.faults``); default none.
    manufactured : ManufacturedSolution, optional
        The manufactured solution whose source terms every rate evaluation adds to the fluid's rates
        (``reference_solver.sources``); none by default.
    """

    dx: float
    c0: float
    t_end: float
    output_dt: float
    dim: int = 2
    h_over_dx: float = 1.3
    kernel: str = "cubic_spline"
    rho0: float = 1000.0
    eos: str = "tait"
    eos_p1: float = 7.0
    eos_p2: float = 0.0
    gravity: tuple[float, float] = (0.0, -9.81)
    body_force: tuple[float, float] = (0.0, 0.0)
    alpha: float = 0.02
    beta: float = 0.0
    viscosity: float = 0.0
    delta_sph: str = "none"
    delta_coefficient: float = 0.1
    boundary: str = "adami"
    wall_slip: str = "no_slip"
    kernel_correction: str = "none"
    viscous_term: str = "morris"
    shifting: str = "none"
    shifting_coefficient: float = 4.0
    shifting_max_fraction: float = 0.1
    integrator: str = "symplectic"
    cfl: float = 0.25
    verlet_euler_interval: int = 40
    hydrostatic_init: bool = True
    snapshot_times: tuple[float, ...] = ()
    domain: tuple[float, float, float, float] | None = None
    periodic: tuple[bool, bool] = (False, False)
    density_band: tuple[float, float] = (0.9, 1.1)
    density_band_fraction: float = 0.05
    dt_floor: float = 1e-8
    steady_ke_fraction: float | None = None
    steady_window: float = 1.0
    n_threads: int | None = None
    faults: Faults = Faults()
    manufactured: ManufacturedSolution | None = None

    def __post_init__(self) -> None:
        if self.dim != 2:
            raise ValueError("only dim = 2 is implemented")
        for option in OPTIONS:
            option_id(option, getattr(self, option))
        for name in ("dx", "c0", "t_end", "output_dt", "h_over_dx", "rho0", "cfl", "dt_floor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be positive and finite, not {value!r}")
        if self.wall_slip == "free_slip" and self.boundary != "adami":
            raise ValueError(
                "wall_slip 'free_slip' needs boundary 'adami' (dynamic walls have no ghost velocity)"
            )
        if not (self.shifting_coefficient > 0.0 and 0.0 < self.shifting_max_fraction <= 0.5):
            raise ValueError("shifting_coefficient must be > 0 and shifting_max_fraction in (0, 0.5]")
        if self.viscosity < 0.0 or self.alpha < 0.0 or self.beta < 0.0:
            raise ValueError("viscosity, alpha and beta must be >= 0")
        if self.verlet_euler_interval < 1:
            raise ValueError("verlet_euler_interval must be >= 1")
        low, high = self.density_band
        if not 0.0 < low < 1.0 < high:
            raise ValueError("density_band must satisfy 0 < low < 1 < high")
        for name in ("gravity", "body_force"):
            value = tuple(float(v) for v in getattr(self, name))
            if len(value) != 2 or not all(math.isfinite(v) for v in value):
                given = getattr(self, name)
                raise ValueError(f"{name} must be two finite numbers (x, y) [m/s^2], not {given!r}")
            setattr(self, name, value)
        self.snapshot_times = tuple(sorted(float(t) for t in self.snapshot_times))
        if len(self.periodic) != 2:
            raise ValueError(f"periodic must be two booleans (x, y), not {self.periodic!r}")
        self.periodic = (bool(self.periodic[0]), bool(self.periodic[1]))
        if self.domain is not None:
            box = tuple(float(v) for v in self.domain)
            if not (len(box) == 4 and box[1] > box[0] and box[3] > box[2]):
                raise ValueError(
                    f"domain must be (x_min, x_max, y_min, y_max), non-empty, not {self.domain!r}"
                )
            self.domain = box
        if any(self.periodic) and self.domain is None:
            raise ValueError("periodic boundaries need the domain (x_min, x_max, y_min, y_max): one period")

    @property
    def h(self) -> float:
        """Smoothing length h = h_over_dx dx [m]."""
        return self.h_over_dx * self.dx

    @property
    def support_radius(self) -> float:
        """Kernel support radius [m] (2h for the cubic spline and Wendland C2, 3h for the quintic)."""
        return KERNEL_RADIUS[self.kernel] * self.h


@dataclass
class Probes:
    """Quantities sampled at every output time, besides the energies and the mass (always recorded).

    Parameters
    ----------
    gauge_names, gauge_x : tuple
        Water-level gauges: names and positions x [m].
    point_names, point_x, point_y : tuple
        Point probes of velocity and pressure: names and positions [m].
    tracked_names, tracked_x0, tracked_y0 : tuple
        Tracked particles: the fluid particle nearest to (x0, y0) [m] at t = 0 is followed.
    region_names, region_x_min, region_x_max : tuple
        Regions x_min <= x < x_max [m] whose fluid volume is recorded.
    front_position : bool
        Record the position of the front of the connected fluid.
    """

    gauge_names: tuple[str, ...] = ()
    gauge_x: tuple[float, ...] = ()
    point_names: tuple[str, ...] = ()
    point_x: tuple[float, ...] = ()
    point_y: tuple[float, ...] = ()
    tracked_names: tuple[str, ...] = ()
    tracked_x0: tuple[float, ...] = ()
    tracked_y0: tuple[float, ...] = ()
    region_names: tuple[str, ...] = ()
    region_x_min: tuple[float, ...] = ()
    region_x_max: tuple[float, ...] = ()
    front_position: bool = False

    def __post_init__(self) -> None:
        groups = {
            "gauge": ("gauge_names", "gauge_x"),
            "point": ("point_names", "point_x", "point_y"),
            "tracked": ("tracked_names", "tracked_x0", "tracked_y0"),
            "region": ("region_names", "region_x_min", "region_x_max"),
        }
        for group, names in groups.items():
            values = [tuple(getattr(self, name)) for name in names]
            if len({len(v) for v in values}) != 1:
                raise ValueError(f"{group} names and coordinates must have the same length")
            setattr(self, names[0], tuple(str(v) for v in values[0]))
            for name, value in zip(names[1:], values[1:], strict=True):
                setattr(self, name, tuple(float(v) for v in value))
