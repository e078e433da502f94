"""Stage 5, the manufactured solution's source terms: added to every fluid particle's rates after the pair
loop, at the particle's position, and only where a case declares a manufactured solution.

The system is the no-slip MMS channel at its coarsest rung, whose pair loop is Poiseuille's variant (Wendland
C2, Morris, Adami walls, periodic in x, no artificial viscosity), so no new loop is compiled here.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from reference_solver.layout import F_AX, F_AY, F_DRHO, F_X, F_Y, T_KIND
from reference_solver.runner import System, rates_at_start, source_params
from reference_solver.sources import NO_SOURCE
from validation.case import load_case
from validation.schema.manufactured import solution_parameters
from validation.solvers.reference_sph import build_config, build_setup
from validation.theory import manufactured

CASES = Path(__file__).resolve().parents[2] / "cases"


def _rates(case_name: str, dx: float, forced: bool) -> tuple[np.ndarray, np.ndarray]:
    case = load_case(CASES / f"{case_name}.yaml")
    config = build_config(case, case.numerics, dx, case.t_end)
    if not forced:
        config = replace(config, manufactured=None)
    system = System(build_setup(case, dx), config)
    rates_at_start(system)
    fluid = system.tags[T_KIND] == 0
    order = np.lexsort((system.fields[F_Y][fluid], system.fields[F_X][fluid]))
    f = system.fields[:, fluid][:, order]
    return f[[F_X, F_Y]], f[[F_DRHO, F_AX, F_AY]]


@pytest.mark.parametrize("case_name", ["mms_noslip_wall", "mms_free_slip_wall"])
def test_the_source_terms_are_added_to_each_fluid_particle(case_name: str) -> None:
    positions, forced = _rates(case_name, 0.05, True)
    same, bare = _rates(case_name, 0.05, False)
    assert np.array_equal(positions, same)
    case = load_case(CASES / f"{case_name}.yaml")
    expected = manufactured.sources(positions[0], positions[1], 0.0, solution_parameters(case))
    np.testing.assert_allclose(forced - bare, expected, rtol=0.0, atol=1e-12 * np.abs(expected).max())
    assert np.abs(expected[1:]).max() > 1.0


def test_a_run_without_a_manufactured_solution_has_no_source_stage() -> None:
    case = load_case(CASES / "poiseuille.yaml")
    assert source_params(build_config(case, case.numerics, 0.01, case.t_end)) == NO_SOURCE


def test_the_sources_keep_the_solutions_constants_under_a_planted_fault() -> None:
    """A fault of the solver's viscosity or sound speed leaves the forced equations' own constants."""
    from reference_solver.faults import plant_fault

    case = load_case(CASES / "mms_noslip_wall.yaml")
    config = build_config(case, case.numerics, 0.05, case.t_end)
    for fault in ("viscosity_1e-3", "c0_div3"):
        assert source_params(plant_fault(config, fault)) == source_params(config)
