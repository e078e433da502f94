"""The manufactured solutions: the source terms are the residuals of the fields, the walls hold exactly.

Every derivative here is a fourth-order central difference of the field functions themselves (u, v, p, rho
at shifted points), never the formulas' own derivatives, and the residual of the forced equations is written
out again from the equations (docs/code_verification.md, section 10):

    S_rho = rho_t + u . grad rho + rho div v,
    S_v = v_t + (v . grad) v + grad p / rho - nu [lap v + (grad rho . grad) v / rho].

A planted sign error in the source terms (the viscous or the pressure term with the wrong sign) is refused.
"""

from __future__ import annotations

import numpy as np
import pytest

from reference_solver.sources import wcsph_residuals
from validation.theory import manufactured

STEP = 1e-3
"""Finite-difference step [m] (the fields vary on 1 / (2 pi) m: a truncation error ~ (2 pi STEP)^4 / 30)."""

TOLERANCE = 1e-6
"""Relative L2 mismatch allowed between the source terms and the finite-difference residuals."""


def _parameters(name: str):
    return manufactured.parameters(
        name, velocity=1.0, pressure=2000.0, background=500.0, length=1.0, height=1.0, rho0=1000.0,
        c0=20.0, eos="tait", eos_p1=7.0, eos_p2=0.0, viscosity=0.01,
    )  # fmt: skip


def _field(sp, row: int):
    return lambda x, y, t: manufactured.fields(x, y, t, sp)[row]


def _d(f, x, y, t, axis: int, order: int = 1):
    """Fourth-order central difference of f along x (axis 0), y (1) or t (2)."""

    def at(k: float):
        return f(x + k * STEP * (axis == 0), y + k * STEP * (axis == 1), t + k * STEP * (axis == 2))

    if order == 1:
        return (-at(2) + 8 * at(1) - 8 * at(-1) + at(-2)) / (12 * STEP)
    return (-at(2) + 16 * at(1) - 30 * at(0) + 16 * at(-1) - at(-2)) / (12 * STEP**2)


def _fd_residuals(sp, x, y, t):
    """(S_rho, S_u, S_v) from finite differences of the fields u, v, p, rho."""
    u, v, p, rho = (_field(sp, r) for r in range(4))
    uu, vv, rr = u(x, y, t), v(x, y, t), rho(x, y, t)
    grad = {
        name: (_d(f, x, y, t, 0), _d(f, x, y, t, 1))
        for name, f in (("u", u), ("v", v), ("p", p), ("rho", rho))
    }
    lap = {name: _d(f, x, y, t, 0, 2) + _d(f, x, y, t, 1, 2) for name, f in (("u", u), ("v", v))}
    s_rho = (
        _d(rho, x, y, t, 2) + uu * grad["rho"][0] + vv * grad["rho"][1] + rr * (grad["u"][0] + grad["v"][1])
    )
    out = [s_rho]
    for axis, name in enumerate(("u", "v")):
        g = grad[name]
        viscous = lap[name] + (grad["rho"][0] * g[0] + grad["rho"][1] * g[1]) / rr
        time = _d({"u": u, "v": v}[name], x, y, t, 2)
        out.append(time + uu * g[0] + vv * g[1] + grad["p"][axis] / rr - sp.nu * viscous)
    return np.array(out)


def _points(n: int = 200, seed: int = 3):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 1.0, n), rng.uniform(0.05, 0.95, n), 0.3


def _mismatch(computed: np.ndarray, expected: np.ndarray, row: int) -> float:
    scale = max(np.linalg.norm(expected[1:]), 1e-300) if row == 0 else np.linalg.norm(expected[row])
    return float(np.linalg.norm(computed[row] - expected[row]) / scale)


@pytest.mark.parametrize("name", sorted(manufactured.SOLUTIONS))
def test_sources_are_the_residuals_of_the_fields(name: str) -> None:
    sp = _parameters(name)
    x, y, t = _points()
    expected = _fd_residuals(sp, x, y, t)
    computed = manufactured.sources(x, y, t, sp)
    for row in range(3):
        assert _mismatch(computed, expected, row) < TOLERANCE, (name, row)
    # the continuity source vanishes (div v = 0, p a function of psi), the momentum ones do not
    assert np.max(np.abs(computed[0])) < 1e-9 * np.max(np.abs(computed[1:]))
    assert np.linalg.norm(computed[1]) > 1.0 and np.linalg.norm(computed[2]) > 1.0


@pytest.mark.parametrize("name", sorted(manufactured.SOLUTIONS))
def test_a_sign_error_in_the_source_terms_is_refused(name: str) -> None:
    """The sources with the viscous term's sign flipped, or the pressure gradient's, miss the residuals."""
    sp = _parameters(name)
    x, y, t = _points()
    expected = _fd_residuals(sp, x, y, t)
    values = manufactured.fields(x, y, t, sp)
    flipped_p = values.copy()
    flipped_p[8:10] *= -1.0  # p_x, p_y
    for planted, nu in ((values, -sp.nu), (flipped_p, sp.nu)):
        wrong = np.array([wcsph_residuals(tuple(planted[:, i]), 0.0, nu) for i in range(x.size)]).T
        assert max(_mismatch(wrong, expected, row) for row in (1, 2)) > 1e3 * TOLERANCE


def test_the_walls_hold_exactly() -> None:
    """No slip: u = v = 0 and dp/dy = 0 at y = 0, H; free slip: v = 0, du/dy = 0 and dp/dy = 0 there."""
    x = np.linspace(0.0, 1.0, 41)
    for name in manufactured.SOLUTIONS:
        sp = _parameters(name)
        u, v, p = (_field(sp, r) for r in range(3))
        for wall in (0.0, 1.0):
            y = np.full_like(x, wall)
            assert np.max(np.abs(v(x, y, 0.0))) < 1e-12
            assert np.max(np.abs(_d(p, x, y, 0.0, 1))) < 1e-6 * sp.pressure
            if name == "no_slip_channel":
                assert np.max(np.abs(u(x, y, 0.0))) < 1e-12
                assert np.max(np.abs(_d(u, x, y, 0.0, 1))) > 1.0  # a wall shear, not a trivial wall
            else:
                assert np.max(np.abs(_d(u, x, y, 0.0, 1))) < 1e-6
                assert np.max(np.abs(u(x, y, 0.0))) > 0.9  # the fluid slips
    assert all(
        manufactured.pressure(x, np.full_like(x, 0.3), 0.0, _parameters(n)).min() >= 0.0
        for n in manufactured.SOLUTIONS
    )


def test_an_unknown_solution_is_refused() -> None:
    with pytest.raises(ValueError, match="known: no_slip_channel, free_slip_channel"):
        _parameters("no_slip")
