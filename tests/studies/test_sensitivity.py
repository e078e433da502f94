"""``sphval sensitivity``: the matrix logic on synthetic check results, the run folders keyed by the fault,
the expectations file, and one end-to-end run of the command on the hydrostatic tank at a coarse dx."""

from __future__ import annotations

import csv
import math

import pytest

from validation.checks.base import ERROR, FAIL, NOT_APPLICABLE, PASS, CheckResult
from validation.runs.store import RunRecord, finished_run, run_case, run_dir, run_key
from validation.studies.sensitivity import (
    CONTROL,
    Cell,
    FaultRun,
    Matrix,
    cells_for_run,
    load_matrix,
    lost_catches,
    plan,
    render_markdown,
    write_matrix,
)


def _run(case: str, fault: str, dx: float = 0.025, status: str = "ok", reason: str = "t_end") -> FaultRun:
    return FaultRun(case, fault, "reference_sph", dx, 2.0, True, status, reason)


def _cell(case: str, fault: str, check: str, verdict: str) -> Cell:
    caught = verdict in (FAIL, ERROR)
    value = 0.05 if verdict == FAIL else 0.01  # tolerance 0.02
    return Cell(case, fault, check, "reference_sph", value, 0.02, verdict, caught, "relative_l2")


def _matrix(rows: dict[str, dict[str, str]], expectations: dict | None = None, dx: float = 0.025) -> Matrix:
    """A one-case matrix: ``rows = {fault: {check: verdict}}``."""
    cells = [_cell("tank", f, c, v) for f, checks in rows.items() for c, v in checks.items()]
    runs = [_run("tank", f, dx) for f in rows]
    return Matrix(cells=cells, runs=runs, expectations={"tank": expectations or {}})


PASSING = {"pressure": PASS, "at_rest": PASS}


def test_caught_expected_blind_and_unexpected_blind_are_told_apart():
    m = _matrix(
        {
            CONTROL: PASSING,
            "gravity_plus5": {"pressure": FAIL, "at_rest": PASS},
            "viscosity_1e-2": PASSING,
            "alpha_x5": PASSING,
        },
        expectations={"viscosity_1e-2": "still water"},
    )
    s = m.summary("tank")
    assert s.defects == ["gravity_plus5", "viscosity_1e-2", "alpha_x5"]
    assert s.caught == {"gravity_plus5": ["pressure"]}
    assert s.expected_blind == {"viscosity_1e-2": "still water"}
    assert s.unexpected_blind == ["alpha_x5"]
    assert not s.control_failures and not s.passed and not m.passed
    text = render_markdown(m)
    assert "**UNEXPECTEDLY BLIND**" in text and "`viscosity_1e-2`: still water" in text


def test_every_defect_caught_or_expected_blind_passes():
    m = _matrix(
        {CONTROL: PASSING, "gravity_plus5": {"pressure": FAIL, "at_rest": ERROR}, "gate_lag": PASSING},
        expectations={"gate_lag": "no moving body"},
    )
    assert m.passed
    assert m.summary("tank").caught == {"gravity_plus5": ["pressure", "at_rest"]}


def test_a_failing_control_fails_the_matrix_loudly():
    m = _matrix(
        {CONTROL: {"pressure": FAIL, "at_rest": PASS}, "gravity_plus5": {"pressure": FAIL, "at_rest": PASS}}
    )
    s = m.summary("tank")
    assert [c.check for c in s.control_failures] == ["pressure"]
    assert not m.passed
    assert "CONTROL FAILS" in render_markdown(m)


def test_a_missing_control_fails_the_matrix():
    m = _matrix({"gravity_plus5": {"pressure": FAIL}})
    assert m.summary("tank").control_failures and not m.passed


def test_an_expected_blind_spot_that_is_caught_is_reported_as_stale():
    m = _matrix(
        {CONTROL: PASSING, "alpha_x5": {"pressure": FAIL, "at_rest": PASS}},
        expectations={"alpha_x5": "still water"},
    )
    s = m.summary("tank")
    assert s.stale_expectations == {"alpha_x5": ["pressure"]} and m.passed
    assert "stale" in render_markdown(m)


def test_a_catch_just_past_the_tolerance_is_marked_narrow():
    m = _matrix(
        {
            CONTROL: PASSING,
            "dt_x1.5": {"pressure": FAIL, "at_rest": PASS},
            "c0_div3": {"pressure": FAIL, "at_rest": ERROR},
        }
    )
    m.cell("tank", "dt_x1.5", "pressure").value = 0.0202  # tolerance 0.02
    m.cell("tank", "c0_div3", "pressure").value = 0.0202
    s = m.summary("tank")
    assert s.narrow == ["dt_x1.5"]  # c0_div3 is also caught by an error, which is never narrow
    assert m.passed and "1 narrowly" in render_markdown(m)


def test_largest_shift_is_measured_from_the_control_in_tolerances():
    m = _matrix({CONTROL: PASSING, "alpha_x5": PASSING})
    m.cell("tank", "alpha_x5", "at_rest").value = 0.016  # the control's is 0.01, the tolerance 0.02
    check, moved = m.largest_shift("tank", "alpha_x5")
    assert check == "at_rest" and moved == pytest.approx(0.3)
    assert "`at_rest` +0.30 tol" in render_markdown(m)


class _Case:
    name = "tank"


def _result(check: str, verdict: str, value: float = 0.01) -> CheckResult:
    return CheckResult(
        "tank", check, "reference_sph", 0.025, "relative_l2", value, 0.02, verdict, "ref", "req"
    )


def _record(status: str, reason: str) -> RunRecord:
    return RunRecord("tank", "reference_sph", 0.025, "default", "/nowhere", status, reason)


def test_a_run_that_stopped_early_fails_every_check_with_its_reason():
    results = [_result("pressure", PASS), _result("at_rest", NOT_APPLICABLE, math.nan)]
    cells = cells_for_run(_Case(), "c0_div3", results, _record("stopped", "density_band"), {})
    assert [c.verdict for c in cells] == [FAIL, FAIL]
    assert all(c.caught and "density_band" in c.detail for c in cells)
    assert not any(c.narrow for c in cells)  # failed by the stop, not by a metric just past its tolerance


def test_na_where_the_control_applied_is_caught_but_na_on_both_is_not():
    results = [_result("pressure", NOT_APPLICABLE, math.nan), _result("at_rest", NOT_APPLICABLE, math.nan)]
    control = {"pressure": PASS, "at_rest": NOT_APPLICABLE}
    cells = cells_for_run(_Case(), "gravity_plus5", results, _record("ok", "t_end"), control)
    assert [c.caught for c in cells] == [True, False]
    assert "pass on the control" in cells[0].detail


def test_lost_catches_lists_defects_no_longer_caught_at_the_same_numerics():
    before = _matrix({CONTROL: PASSING, "gravity_plus5": {"pressure": FAIL, "at_rest": PASS}})
    after = _matrix({CONTROL: PASSING, "gravity_plus5": PASSING})
    lost = lost_catches(before, after)
    assert [(x.case, x.fault, x.previously_caught_by) for x in lost] == [
        ("tank", "gravity_plus5", ("pressure",))
    ]
    assert "no longer caught" in lost[0].describe()
    assert lost_catches(after, before) == []
    assert lost_catches(before, _matrix({CONTROL: PASSING, "gravity_plus5": PASSING}, dx=0.05)) == []


def test_matrix_files_round_trip(tmp_path):
    m = _matrix({CONTROL: PASSING, "gravity_plus5": {"pressure": FAIL, "at_rest": NOT_APPLICABLE}})
    m.cells[-1].value = math.nan
    paths = write_matrix(m, tmp_path)
    back = load_matrix(tmp_path)
    assert back.cases == ["tank"] and back.passed == m.passed
    assert back.summary("tank").caught == m.summary("tank").caught
    assert math.isnan(back.cells[-1].value)
    assert render_markdown(back) == paths["md"].read_text()
    assert render_markdown(back, level=2).startswith("## Sensitivity") and "\n### tank\n" in render_markdown(
        back, 2
    )
    rows = list(csv.DictReader(paths["csv"].open()))
    assert len(rows) == len(m.cells)
    assert {"case", "fault", "check", "solver", "value", "tolerance", "verdict", "caught"} <= set(rows[0])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["matrix.csv", "matrix.json", "matrix.md"]


# ------------------------------------------------------------------------------ runs keyed by the fault


def test_run_folder_and_key_differ_by_fault(tmp_path):
    assert run_dir(tmp_path, "c", "reference_sph", 0.02) != run_dir(
        tmp_path, "c", "reference_sph", 0.02, fault="gravity_plus5"
    )
    assert run_dir(tmp_path, "c", "reference_sph", 0.02, fault="none") == run_dir(
        tmp_path, "c", "reference_sph", 0.02
    )
    correct = run_key("sha", "reference_sph", 0.02, 1.0, {})
    assert "fault" not in correct  # the keys of runs made before faults existed stay valid
    assert run_key("sha", "reference_sph", 0.02, 1.0, {}, "gravity_plus5") != correct


def test_a_faulted_run_is_never_reused_as_a_correct_one(tiny_case, tmp_path):
    root = tmp_path / "runs"
    correct = run_case(tiny_case, "reference_sph", dx=0.04, t_end=0.02, root=root)
    assert correct.status == "ok" and correct.fault == CONTROL
    faulted = run_case(tiny_case, "reference_sph", dx=0.04, t_end=0.02, root=root, fault="gravity_plus5")
    assert not faulted.reused and faulted.folder != correct.folder and faulted.fault == "gravity_plus5"
    assert finished_run(tiny_case, "reference_sph", dx=0.04, t_end=0.02, root=root).folder == correct.folder
    again = finished_run(tiny_case, "reference_sph", dx=0.04, t_end=0.02, root=root, fault="gravity_plus5")
    assert again.folder == faulted.folder and again.key["fault"] == "gravity_plus5"
    assert finished_run(tiny_case, "reference_sph", dx=0.04, t_end=0.02, root=root, fault="c0_div3") is None


def test_a_fault_is_refused_for_a_solver_that_takes_none(tiny_case, tmp_path):
    with pytest.raises(ValueError, match="takes no planted fault"):
        run_case(tiny_case, "swe_fipy", dx=0.04, root=tmp_path, fault="gravity_plus5")
    with pytest.raises(ValueError, match="unknown fault"):
        run_case(tiny_case, "reference_sph", dx=0.04, root=tmp_path, fault="gravity_x2")


# --------------------------------------------------------------------------------- plan, expectations


@pytest.mark.parametrize("pysph_here", [False, True])
def test_plan_always_runs_the_control_and_the_peers_unfaulted(monkeypatch, pysph_here):
    """The installed peers run unfaulted beside the control, whether PySPH is installed here or not (it is
    after ``make bench``)."""
    from validation.case import resolve_case_path
    from validation.solvers import ADAPTERS

    monkeypatch.setattr(ADAPTERS["pysph"], "available", lambda: (pysph_here, "as the test says"))
    tasks = plan([resolve_case_path("dam_break")], ["gravity_plus5"])
    assert [(t.solver, t.fault) for t in tasks] == [
        *([("pysph", CONTROL)] if pysph_here else []),
        ("swe_fipy", CONTROL),
        ("reference_sph", CONTROL),
        ("reference_sph", "gravity_plus5"),
    ]
    assert {t.dx for t in tasks} == {0.025} and {t.t_end for t in tasks} == {2.5}
    with pytest.raises(ValueError, match="unknown fault"):
        plan([resolve_case_path("dam_break")], ["gravity_x2"])


# ----------------------------------------------------------------------------------------- end to end


def test_sensitivity_command_on_the_hydrostatic_tank(tmp_path, capsys):
    """Two defects on the still tank at a coarse dx: gravity is caught by the pressure checks, the viscosity
    is expected blind (still water), the control passes: exit 0. Without the expectations the viscosity is
    unexpectedly blind: exit 1 (the runs are reused)."""
    from validation.cli.main import main

    out = tmp_path / "sens"
    args = ["sensitivity", "hydrostatic_tank", "--fault", "gravity_plus5", "--fault", "viscosity_1e-2"]
    args += ["--dx", "0.1", "--t-end", "2.0", "--workers", "1", "--no-orders", "--out", str(out)]
    assert main(args) == 0
    m = load_matrix(out / "matrix.json")
    s = m.summary("hydrostatic_tank")
    assert not s.control_failures
    assert "pressure_profile" in s.caught["gravity_plus5"]
    assert list(s.expected_blind) == ["viscosity_1e-2"] and not s.unexpected_blind
    assert all(not r.default_numerics and r.dx == 0.1 for r in m.runs)
    assert (out / "runs" / "hydrostatic_tank" / "reference_sph" / "fault-gravity_plus5" / "dx0.1").is_dir()
    assert "(non-default)" in (out / "matrix.md").read_text()

    empty = tmp_path / "none.yaml"
    empty.write_text("{}\n")
    assert main([*args, "--expectations", str(empty)]) == 1
    again = load_matrix(out)
    assert again.summary("hydrostatic_tank").unexpected_blind == ["viscosity_1e-2"]
    assert all(r.reused for r in again.runs)
    assert "unexpectedly blind 1 (viscosity_1e-2)" in capsys.readouterr().out


def test_sensitivity_command_refuses_an_unknown_fault(capsys):
    from validation.cli.main import main

    assert main(["sensitivity", "hydrostatic_tank", "--fault", "gravity_x2"]) == 2
    assert "unknown fault 'gravity_x2'" in capsys.readouterr().err


def _coarse_tank(tmp_path):
    """A copy of the still tank with one rung fewer (ladder 0.1, 0.05) that asserts order 2 on its pressure
    checks."""
    import yaml

    from validation.case import CASES_DIR

    data = yaml.safe_load((CASES_DIR / "hydrostatic_tank.yaml").read_text())
    data["numerics"]["dx"] = 0.05
    data["convergence"] = {"default": [0.1, 0.05]}
    case_path = tmp_path / "coarse_tank.yaml"
    case_path.write_text(yaml.safe_dump(data, sort_keys=False))
    return case_path


def test_the_plan_adds_rung_runs_for_a_case_that_asserts_an_order(tmp_path):
    from validation.case import load_case, resolve_case_path
    from validation.studies.sensitivity.plan import asserted_orders

    case_path = _coarse_tank(tmp_path)
    assert asserted_orders(load_case(case_path)) == ["pressure_profile", "bottom_pressure"]
    tasks = plan([case_path], ["gravity_plus5"])
    assert sorted((t.fault, t.dx, t.rung) for t in tasks if t.solver == "reference_sph") == [
        ("gravity_plus5", 0.05, False),
        ("gravity_plus5", 0.1, True),
        (CONTROL, 0.05, False),
        (CONTROL, 0.1, True),
    ]
    assert all(not t.rung for t in plan([case_path], ["gravity_plus5"], orders=False))
    assert all(not t.rung for t in plan([case_path], ["gravity_plus5"], dx=0.1))  # non-default: no ladder
    assert not asserted_orders(load_case(resolve_case_path("dam_break")))  # its order is the FiPy model's


@pytest.mark.slow
def test_order_cells_judge_the_observed_order_over_the_ladder_with_the_fault_at_every_rung(tmp_path):
    """The real command on the coarse tank: one order cell per asserted check and fault, the observed order
    of the same convergence row ``make validate`` computes, judged by the case's band."""
    from validation.cli.main import main

    case_path = _coarse_tank(tmp_path)
    out = tmp_path / "sens"
    args = ["sensitivity", str(case_path), "--fault", "gravity_plus5", "--workers", "1"]
    args += ["--out", str(out), "--runs", str(tmp_path / "runs")]
    main(args)
    m = load_matrix(out)
    assert m.cases == ["hydrostatic_tank"] and m.fault_names("hydrostatic_tank") == [CONTROL, "gravity_plus5"]
    assert [r.dx for r in m.rungs("hydrostatic_tank", CONTROL)] == [0.1]
    assert m.run("hydrostatic_tank", CONTROL).dx == 0.05
    for fault in (CONTROL, "gravity_plus5"):
        cell = m.cell("hydrostatic_tank", fault, "pressure_profile (order)")
        coarse = m.cell("hydrostatic_tank", fault, "pressure_profile")
        assert cell is not None and cell.is_order and cell.expected == 2.0 and cell.tolerance == 0.4
        assert math.isfinite(cell.value) and "over dx = 0.05, 0.1" in cell.detail
        assert f"{coarse.value:.3g}" in cell.detail  # the metric at the matrix's dx is the finest rung's
        assert cell.verdict == (PASS if abs(cell.value - 2.0) <= 0.4 else FAIL)
        assert cell.caught == (fault != CONTROL and cell.verdict == FAIL)
    text = (out / "matrix.md").read_text()
    assert "`pressure_profile (order)`" in text and "/ 2 ± 0.4" in text
    rows = list(csv.DictReader((out / "matrix.csv").open()))
    assert {r["expected_order"] for r in rows if r["check"].endswith("(order)")} == {"2.0"}


def test_an_order_cell_is_narrow_just_outside_its_band_and_a_stop_is_never_narrow():
    def order(value: float) -> Cell:
        return Cell(
            "tank", "x", "p (order)", "reference_sph", value, 0.4, FAIL, True, "observed_order", "", 2.0
        )

    assert order(1.58).is_order and order(1.58).narrow  # 0.42 outside 2 +- 0.4: within 1.1 bands
    assert not order(1.0).narrow  # far outside
    assert not order(2.0).narrow  # inside its band: failed by a rung's stop, not narrowly
    metric = Cell("tank", "x", "p", "reference_sph", 0.021, 0.02, FAIL, True, "relative_l2")
    assert not metric.is_order and metric.narrow


def test_update_drops_an_old_row_of_a_fault_now_na_on_the_case():
    """A fault measured on a case by an older matrix and found n/a on it now (it cannot act there) is no row
    of the case: kept, it would count as unexpectedly blind though it was never run on the current code."""
    from validation.studies.sensitivity import merge_matrices

    old = _matrix({CONTROL: PASSING, "gate_lag": PASSING, "alpha_x5": PASSING})
    old.provenance = {"git_commit": "a" * 40}
    new = _matrix({CONTROL: PASSING})
    new.provenance = {"git_commit": "b" * 40}
    new.not_applicable = {"tank": {"gate_lag": "no moving body"}}
    merged = merge_matrices(old, new, {"tank": {}})
    assert merged.fault_names("tank") == [CONTROL, "alpha_x5"]
    s = merged.summary("tank")
    assert "gate_lag" not in s.unexpected_blind and s.not_applicable == {"gate_lag": "no moving body"}
    assert s.unexpected_blind == ["alpha_x5"]  # an old row the new matrix says nothing of is kept


def test_update_keeps_the_rows_not_rerun_with_the_commit_they_were_measured_at():
    from validation.studies.sensitivity import merge_matrices

    old = _matrix(
        {CONTROL: PASSING, "gravity_plus5": {"pressure": FAIL, "at_rest": PASS}, "alpha_x5": PASSING}
    )
    old.provenance = {"git_commit": "a" * 40}
    new = _matrix({CONTROL: {**PASSING, "moved": PASS}, "alpha_x5": {**PASSING, "moved": FAIL}})
    new.provenance = {"git_commit": "b" * 40}
    merged = merge_matrices(old, new, {"tank": {}})
    assert merged.fault_names("tank") == [CONTROL, "gravity_plus5", "alpha_x5"]
    assert merged.run("tank", "gravity_plus5").commit == "a" * 40
    assert merged.run("tank", "alpha_x5").commit == "b" * 40
    assert merged.cell("tank", "alpha_x5", "moved").caught  # the new row replaced the old one whole
    assert merged.cell("tank", "gravity_plus5", "moved") is None  # the old row never had that check
    assert merged.summary("tank").caught == {"gravity_plus5": ["pressure"], "alpha_x5": ["moved"]}
    assert merged.passed and merged.provenance["kept_rows_from"] == ["a" * 40]
    text = render_markdown(merged)
    assert "`gravity_plus5` (aaaaaaa)" in text and "kept by `--update`" in text
    assert Matrix.from_dict(merged.to_dict()).run("tank", "gravity_plus5").commit == "a" * 40


def test_a_check_the_control_fails_catches_nothing():
    """Every Poiseuille defect once read as caught by the order cells that the correct solver fails too: a
    failure on a faulted run of a check the control fails is no catch; one the control passes is."""
    from validation.studies.sensitivity.evaluation import _not_where_the_control_fails
    from validation.studies.sensitivity.matrix import Cell

    def cell(check: str) -> Cell:
        return Cell("tank", "kernel_w_x1.05", check, "reference_sph", 1.7, 0.25, FAIL, True, "observed_order")

    control = {"profile (order)": FAIL, "profile": PASS, "at_rest": ERROR}
    assert not _not_where_the_control_fails(cell("profile (order)"), control).caught
    assert (
        "the control fails this check too"
        in _not_where_the_control_fails(cell("profile (order)"), control).detail
    )
    assert not _not_where_the_control_fails(cell("at_rest"), control).caught
    assert _not_where_the_control_fails(cell("profile"), control).caught
