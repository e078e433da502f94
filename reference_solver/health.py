"""Health checks of a running simulation and the steady-state stop, each giving a readable stop reason.

The time loop never raises: when a check fails the runner stops, keeps everything recorded up to the last
good output, and returns the reason as a sentence. Checks, in order:

* non-finite values (position, velocity, density, pressure) of any fluid particle: ``"NaN in density at
  t=0.412 s, step 1234"``; inside the step loop a non-finite time step (from a non-finite velocity or
  acceleration) is reported the same way, naming the first non-finite field found;
* density: more than ``density_band_fraction`` of the fluid outside ``density_band`` times rho0;
* domain: a fluid particle outside the domain box (not checked in a periodic direction, where the particles
  are wrapped into the box);
* time step below ``dt_floor`` (step loop);
* a fluid particle crossing the core line (mid-plane) of a moving body (step loop,
  ``integrators.count_body_crossings``).

>>> detector = SteadyState(fraction=0.1, window=0.5)
>>> [detector.update(t, ke) for t, ke in [(0.0, 0.0), (0.2, 1.0), (0.5, 0.05), (0.8, 0.02), (1.1, 0.01)]]
[False, False, False, True, True]
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .layout import F_P, F_RHO, F_VX, F_VY, F_X, F_Y, FLUID, T_ID, T_KIND

_FIELD_NAMES = ((F_RHO, "density"), (F_P, "pressure"), (F_X, "x"), (F_Y, "y"), (F_VX, "vx"), (F_VY, "vy"))


def non_finite_field(fields: np.ndarray, tags: np.ndarray) -> str | None:
    """Name of the first fluid field holding a NaN or infinity, or None."""
    fluid = tags[T_KIND] == FLUID
    for row, name in _FIELD_NAMES:
        if not np.all(np.isfinite(fields[row][fluid])):
            return name
    return None


def check_state(
    fields: np.ndarray,
    tags: np.ndarray,
    t: float,
    step: int,
    rho0: float,
    density_band: tuple[float, float],
    density_band_fraction: float,
    domain: tuple[float, float, float, float],
    periodic: tuple[bool, bool] = (False, False),
) -> str | None:
    """Check the particle state at an output time; the stop reason, or None when healthy.

    Parameters
    ----------
    fields, tags : numpy.ndarray
        Particle arrays (rows as in ``reference_solver.layout``).
    t : float
        Time [s].
    step : int
        Step count.
    rho0 : float
        Reference density [kg/m^3].
    density_band : tuple of float
        (low, high) bounds of rho / rho0.
    density_band_fraction : float
        Largest tolerated fraction of fluid particles outside the band.
    domain : tuple of float
        (x_min, x_max, y_min, y_max) [m].
    periodic : tuple of bool
        Periodic in x, in y: the particles are wrapped into the box there, and the domain check skips it.
    """
    name = non_finite_field(fields, tags)
    if name is not None:
        return f"NaN in {name} at t={t:.6g} s, step {step}"
    fluid = tags[T_KIND] == FLUID
    n_fluid = int(np.count_nonzero(fluid))
    ratio = fields[F_RHO][fluid] / rho0
    low, high = density_band
    outside = int(np.count_nonzero((ratio < low) | (ratio > high)))
    if n_fluid and outside > density_band_fraction * n_fluid:
        share = 100.0 * outside / n_fluid
        return (
            f"density outside [{low:g}, {high:g}] rho0 for {share:.1f}% of fluid particles "
            f"at t={t:.6g} s, step {step}"
        )
    x = fields[F_X]
    y = fields[F_Y]
    out_x = np.zeros(x.size, dtype=bool) if periodic[0] else (x < domain[0]) | (x > domain[1])
    out_y = np.zeros(y.size, dtype=bool) if periodic[1] else (y < domain[2]) | (y > domain[3])
    out = fluid & (out_x | out_y)
    if np.any(out):
        particle = int(np.min(tags[T_ID][out]))
        return f"particle {particle} left the domain at t={t:.6g} s, step {step}"
    return None


def dt_floor_reason(dt: float, dt_floor: float, t: float, step: int) -> str:
    """Stop reason for a time step below the floor."""
    return f"dt {dt:.3g} s below floor {dt_floor:.3g} s at t={t:.6g} s, step {step}"


def crossing_reason(particle: int, body_name: str, t: float, step: int) -> str:
    """Stop reason for a fluid particle that went through a moving body."""
    return f"fluid particle {particle} crossed moving body '{body_name}' at t={t:.6g} s, step {step}"


class SteadyState:
    """Steady-state stop: kinetic energy below ``fraction`` of its peak over the last ``window`` seconds.

    ``update(t, ke)`` is called at every output time; it returns True once t >= window, the peak kinetic
    energy so far is positive, and every sample in (t - window, t] is at most ``fraction`` times that peak.

    Parameters
    ----------
    fraction : float
        Threshold as a fraction of the peak kinetic energy [-].
    window : float
        Length of the window [s].
    """

    def __init__(self, fraction: float, window: float) -> None:
        self.fraction = fraction
        self.window = window
        self.peak = 0.0
        self.recent: deque[tuple[float, float]] = deque()

    def update(self, t: float, ke: float) -> bool:
        """Record a sample; True when the run has reached the steady state."""
        self.peak = max(self.peak, ke)
        self.recent.append((t, ke))
        while self.recent and self.recent[0][0] <= t - self.window:
            self.recent.popleft()
        if t < self.window or self.peak <= 0.0:
            return False
        return max(k for _, k in self.recent) <= self.fraction * self.peak
