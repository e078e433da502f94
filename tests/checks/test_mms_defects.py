"""The manufactured-solution cases against planted wall defects (``reference_solver.faults``).

On the free-slip case the correct solver's velocity and pressure pass their GCI acceptance over the default
ladder, the unmirrored free-slip ghost velocity and the no-slip/free-slip swap fail the velocity and the wall
mass rho0 V_w fails the pressure; on the no-slip case the swap fails the velocity and the wall mass both (the
correct solver fails the velocity too, its near-wall error stalling under refinement:
docs/code_verification.md, section 10). Those ladders are ``slow`` (about a minute each); the default tier
runs one coarse rung, where the swap moves the velocity error by several times the correct solver's.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from reference_solver.faults import not_applicable
from validation.case import load_case
from validation.checks.base import FAIL, PASS, CheckContext, evaluate
from validation.evaluation.acceptance import accept_by_gci
from validation.solvers.reference_sph import ReferenceSPHAdapter, build_config, build_setup

CASES = Path(__file__).resolve().parents[2] / "cases"

WALL_FAULTS = {
    "mms_free_slip_wall": {
        "free_slip_unmirrored": ("velocity_field",),
        "slip_swap": ("velocity_field",),
        "wall_mass_rho0": ("pressure_field",),
    },
    "mms_noslip_wall": {
        "slip_swap": ("velocity_field",),
        "wall_mass_rho0": ("velocity_field", "pressure_field"),
    },
}
"""The planted wall defects each case must catch, and the checks that catch them."""


def _results(case, fault: str, ladder: list[float]) -> list:
    out = []
    for dx in ladder:
        run = ReferenceSPHAdapter().run(
            case, dx=dx, t_end=case.t_end, overrides={}, case_sha256="", fault=fault
        )
        ctx = CheckContext(
            case=case, solver="reference_sph", dx=dx, results=run.results, snapshots=run.snapshots
        )
        out += [evaluate(ctx, check) for check in case.references]
    accept_by_gci(case, out)
    return out


def _verdict(results: list, check: str) -> str:
    finest = min(r.dx for r in results)
    return next(r for r in results if r.check == check and r.dx == finest).verdict


@pytest.mark.parametrize("name", sorted(WALL_FAULTS))
def test_the_wall_faults_act_on_the_case(name: str) -> None:
    case = load_case(CASES / f"{name}.yaml")
    dx = case.convergence.default[0]
    config, setup = build_config(case, case.numerics, dx, case.t_end), build_setup(case, dx)
    for fault in WALL_FAULTS[name]:
        assert not_applicable(fault, config, setup) == "", fault


@pytest.mark.parametrize("name", sorted(WALL_FAULTS))
def test_a_slip_swap_moves_the_velocity_error_at_a_coarse_rung(name: str) -> None:
    case = load_case(CASES / f"{name}.yaml")
    dx = case.convergence.default[1]
    control, swapped = (
        next(r.value for r in _results(case, fault, [dx]) if r.check == "velocity_field")
        for fault in ("none", "slip_swap")
    )
    assert swapped > 3.0 * control


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(WALL_FAULTS))
def test_the_wall_faults_fail_the_velocity_check_over_the_ladder(name: str) -> None:
    case = load_case(CASES / f"{name}.yaml")
    ladder = case.convergence.default
    control = _results(case, "none", ladder)
    assert _verdict(control, "pressure_field") == PASS
    if name == "mms_free_slip_wall":
        assert _verdict(control, "velocity_field") == PASS
    for fault, checks in WALL_FAULTS[name].items():
        results = _results(case, fault, ladder)
        for check in checks:
            assert _verdict(results, check) == FAIL, (fault, check)
