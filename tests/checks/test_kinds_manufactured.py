"""``manufactured_solution`` on synthetic snapshots, and the ``manufactured:`` block of a case.

Zero error on the exact fields, the planted error on a velocity 2 % too large or a pressure whose excess
over the background is 5 % too large (the near-wall band and the rest reported apart); refusals: an
unknown solution (listing the known ones, with the file and line), a check on a case without a
manufactured solution, a channel that is not the solution's, and the foreign solvers, which add no source
term.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from validation.case import CaseError, load_case, parse_case
from validation.checks.base import CheckContext
from validation.results.format import build_results, build_snapshots
from validation.schema.manufactured import solution_parameters
from validation.theory import manufactured

CASES = Path(__file__).resolve().parents[2] / "cases"
NAMES = ("mms_noslip_wall", "mms_free_slip_wall")
FLOAT32 = 1e-6
"""The snapshots' round-off (float32, validation/results/format.py) in a relative L2 error."""


def _context(case, scale_v: float = 1.0, scale_p: float = 1.0, near_wall_only: bool = False):
    n = 40
    c = (np.arange(n) + 0.5) / n
    gx, gy = np.meshgrid(c, c)
    x, y = gx.ravel(), gy.ravel()
    sp = solution_parameters(case)
    t = case.references[0].time
    ex = manufactured.fields(x, y, t, sp)
    factor_v = np.full(x.size, scale_v)
    if near_wall_only:
        factor_v[(y > 0.1) & (y < 0.9)] = 1.0
    fields = {
        "x": np.vstack([x, x]),
        "y": np.vstack([y, y]),
        "vx": np.vstack([ex[0], factor_v * ex[0]]),
        "vy": np.vstack([ex[1], factor_v * ex[1]]),
        "rho": np.vstack([ex[3], ex[3]]),
        "p": np.vstack([ex[2], sp.background + scale_p * (ex[2] - sp.background)]),
    }
    snaps = build_snapshots(times=np.array([0.0, t]), fields=fields, kind=np.zeros(x.size, dtype=np.int8))
    results = build_results(time=np.array([0.0, t]), series={})
    return CheckContext(case=case, solver="reference_sph", dx=0.025, results=results, snapshots=snaps)


def _check(case, field: str):
    return next(c for c in case.references if c.reference == "manufactured_solution" and c.field == field)


@pytest.mark.parametrize("name", NAMES)
def test_exact_fields_give_zero_and_a_planted_error_its_size(name: str) -> None:
    case = load_case(CASES / f"{name}.yaml")
    velocity, pressure = _check(case, "velocity"), _check(case, "pressure")
    assert velocity.evaluate(_context(case))[0] < FLOAT32
    assert pressure.evaluate(_context(case))[0] < FLOAT32
    assert velocity.evaluate(_context(case, scale_v=1.02))[0] == pytest.approx(0.02, rel=1e-4)
    assert pressure.evaluate(_context(case, scale_p=1.05))[0] == pytest.approx(0.05, rel=1e-4)
    value, detail, parts = velocity.evaluate(_context(case, scale_v=1.1, near_wall_only=True))
    assert parts["interior_share"] < FLOAT32 and parts["near_wall_share"] == pytest.approx(value, rel=1e-4)
    assert parts["near_wall"] == pytest.approx(0.1, rel=1e-4)
    assert 0.01 < value < 0.1 and "of a wall" in detail


def _edited(name: str, old: str, new: str) -> str:
    text = (CASES / f"{name}.yaml").read_text()
    assert old in text
    return text.replace(old, new)


def test_an_unknown_solution_is_refused_with_the_known_ones() -> None:
    text = _edited("mms_noslip_wall", "solution: no_slip_channel", "solution: no_slip_chanel")
    with pytest.raises(CaseError) as info:
        parse_case(text, "mms.yaml")
    message = str(info.value)
    assert "manufactured.solution" in message and "mms.yaml:" in message
    assert "did you mean 'no_slip_channel'?" in message and "free_slip_channel" in message


@pytest.mark.parametrize(
    ("old", "new", "says"),
    [
        ("wall_slip: no_slip", "wall_slip: free_slip", "verifies Adami no_slip walls"),
        ("gravity: 0.0", "gravity: 9.81", "no gravity or body force"),
        ("periodic: [x]", "periodic: [x, y]", "periodic in x alone"),
        (
            "  - {kind: plate, name: upper, y: 1.0, x_range: [0.0, 1.0], side: above}\n",
            "",
            "one plate at y = 0",
        ),
    ],
)
def test_a_channel_that_is_not_the_solutions_is_refused(old: str, new: str, says: str) -> None:
    with pytest.raises(CaseError, match=says):
        parse_case(_edited("mms_noslip_wall", old, new), "mms.yaml")


def test_the_check_needs_a_manufactured_solution() -> None:
    text = _edited(
        "mms_noslip_wall",
        "manufactured: {solution: no_slip_channel, velocity: 0.5, pressure: 250.0, background: 2500.0}\n",
        "",
    )
    with pytest.raises(CaseError, match="declares no manufactured solution"):
        parse_case(text, "mms.yaml")


def test_the_foreign_solvers_are_not_applicable() -> None:
    from validation.solvers.external import SHIPPED_DIR, load_declarations
    from validation.solvers.pysph_setup import unsupported
    from validation.solvers.swe_fipy import SWEFiPyAdapter

    for name in NAMES:
        case = load_case(CASES / f"{name}.yaml")
        assert "takes no source term" in unsupported(case, case.numerics)
        applies, why = SWEFiPyAdapter().applies_to(case)
        assert not applies and "takes no source term" in why
        for solver in load_declarations(SHIPPED_DIR):
            applies, why = solver.applies_to(case)
            assert not applies and "takes no source term" in why, solver.name
