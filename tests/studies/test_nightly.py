"""The nightly: a tiny study on a two-worker LocalCluster, its history, reuse, failures and regressions."""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd
import pytest

from validation.cli.nightly import add_parser
from validation.solvers import get_adapter
from validation.studies.nightly import (
    HISTORY_COLUMNS,
    NightlyTask,
    Thresholds,
    VariantsError,
    VariantTable,
    append_history,
    describe_plan,
    detect_regressions,
    execute_task,
    latest_nightly,
    load_variants,
    plan_nightly,
    read_history,
    run_nightly,
    start_client,
)

TINY_TANK = """\
name: tiny_tank
description: A small still-water tank for the nightly tests (0.4 m wide, 0.2 m deep, 0.05 s).
dimension: 2
gravity: 9.81
t_end: 0.05
fluid:
  rho0: 1000.0
  viscosity: 0.0
  eos: {kind: tait, gamma: 7.0}
  sound_speed: {factor: 10.0, velocity_scale: 1.4}
geometry:
  - {kind: tank, name: tank, origin: [0.0, 0.0], size: [0.4, 0.3], layers: 3}
  - {kind: fluid_block, name: water, origin: [0.0, 0.0], size: [0.4, 0.2]}
probes:
  output_dt: 0.01
  points:
    - {name: y0.05, x: 0.2, y: 0.05}
    - {name: y0.10, x: 0.2, y: 0.1}
numerics:
  dx: 0.04
  kernel: wendland_c2
  delta_sph: {kind: fourtakas, coefficient: 0.1}
  boundary: adami
references:
  - name: pressure_profile
    requirement: The solver carries the hydrostatic pressure through the depth of still water.
    reference: hydrostatic_pressure
    metric: relative_l2
    tolerance: 0.5
    tolerance_source: judgement
    tolerance_reason: A loose bound for a coarse test tank.
    probes: [y0.05, y0.10]
    time_window: [0.02, 0.05]
    convergence:
      expected_order: 1.0
      tolerance: 0.5
      tolerance_source: judgement
      tolerance_reason: A band for a test.
  - name: at_rest
    requirement: Still water stays still (KE / (m g H) below 1e-3).
    reference: kinetic_energy_rest
    metric: max_abs
    tolerance: 1.0e-3
    tolerance_source: judgement
    tolerance_reason: A loose bound for the start of a coarse still tank.
convergence:
  default: [0.04, 0.02]
"""

TWO_VARIANTS = VariantTable(
    solvers=["reference_sph"],
    variants={"default": {}, "delta_half": {"delta_sph": {"kind": "fourtakas", "coefficient": 0.05}}},
)
"""Two variants that share one compiled pair loop (a coefficient is a run-time parameter), so that the
nightly's machinery is tested without a second cold compilation in every worker."""


def _task(path: Path, variant: str = "default", overrides: dict | None = None) -> NightlyTask:
    version = get_adapter("reference_sph").version()
    text = path.read_text(encoding="utf-8")
    return NightlyTask("tiny_tank", text, "reference_sph", version, variant, 0.04, overrides or {})


def night(day: int) -> datetime:
    return datetime(2030, 1, day, 2, 0, 0, tzinfo=UTC)


@pytest.fixture(scope="module")
def client():
    os.environ.setdefault("OMP_WAIT_POLICY", "passive")
    c, cluster = start_client(workers=2)
    yield c
    c.close()
    cluster.close()


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    path = tmp_path / "tiny_tank.yaml"
    path.write_text(TINY_TANK, encoding="utf-8")
    return path


def _run(tiny: Path, tmp_path: Path, client, day: int, variants=None, report=False, **kw):
    return run_nightly(
        [tiny],
        out=tmp_path / "nightly",
        history=tmp_path / "history",
        variants=variants or TWO_VARIANTS,
        ladder="default",
        client=client,
        timeout_s=600.0,  # a limit, not a speed target: a cold child process compiles the solver
        write_report=report,
        echo=lambda msg: None,
        now=night(day),
        **kw,
    )


def _run_json(tmp_path: Path) -> dict[Path, tuple[int, str]]:
    return {
        p: (p.stat().st_mtime_ns, p.read_text(encoding="utf-8"))
        for p in sorted((tmp_path / "nightly" / "runs").rglob("run.json"))
    }


def test_workers_have_one_numba_thread(client):
    threads = client.run(lambda: (os.environ.get("NUMBA_NUM_THREADS"), os.environ.get("OMP_NUM_THREADS")))
    assert len(threads) == 2
    assert set(threads.values()) == {("1", "1")}


def test_tiny_nightly_runs_reuses_resumes_and_flags(tiny: Path, tmp_path: Path, client):
    first = _run(tiny, tmp_path, client, day=1)
    assert len(first.records) == 4
    assert {(r.variant, r.dx) for r in first.records} == {
        (v, dx) for v in TWO_VARIANTS.variants for dx in (0.04, 0.02)
    }
    assert all(r.status == "ok" and not r.reused for r in first.records), [r.reason for r in first.records]
    assert first.exit_code == 0 and first.flags == []
    history = pd.read_csv(tmp_path / "history" / "history.csv")
    assert list(history.columns) == list(HISTORY_COLUMNS)
    assert len(history) == 4 * 2  # 4 runs x 2 checks
    assert set(history["variant"]) == set(TWO_VARIANTS.variants)
    assert set(history["metric"]) == {"pressure_profile.relative_l2", "at_rest.max_abs"}
    assert history["wall_time_s"].gt(0).all()
    pp = history[history["check"] == "pressure_profile"]
    assert pp["observed_order"].map(math.isfinite).all()
    assert (tmp_path / "nightly" / "runs" / "tiny_tank" / "reference_sph" / "delta_half" / "dx0.02").is_dir()

    # a second nightly with unchanged inputs runs nothing
    before = _run_json(tmp_path)
    second = _run(tiny, tmp_path, client, day=2)
    assert all(r.reused for r in second.records)
    assert _run_json(tmp_path) == before
    assert second.exit_code == 0 and second.flags == []
    assert read_history(tmp_path / "history")["nightly_id"].nunique() == 2

    # the next night: an interrupted nightly left one run unfinished (its folder is gone), and the
    # history says the previous nightly was better than now (a regression injected into it)
    gone = tmp_path / "nightly" / "runs" / "tiny_tank" / "reference_sph" / "delta_half" / "dx0.02"
    shutil.rmtree(gone)
    hist = read_history(tmp_path / "history")
    prev = hist["nightly_id"] == latest_nightly(hist)["nightly_id"].iloc[0]
    pp = prev & (hist["check"] == "pressure_profile")
    hist.loc[pp, "value"] = hist.loc[pp, "value"] / 10.0
    hist.loc[pp, "observed_order"] = hist.loc[pp, "observed_order"] + 1.0
    hist.loc[prev, "wall_time_s"] = hist.loc[prev, "wall_time_s"] / 10.0
    hist.to_csv(tmp_path / "history" / "history.csv", index=False)
    loose = Thresholds(value_floor=0.0, wall_floor_s=0.0)
    fourth = _run(tiny, tmp_path, client, day=3, report=True, thresholds=loose)
    # it resumes: only the run whose folder is gone runs again
    rerun = [(r.variant, r.dx) for r in fourth.records if not r.reused]
    assert rerun == [("delta_half", 0.02)]
    assert (gone / "run.json").exists()
    after = _run_json(tmp_path)
    assert {p: v for p, v in after.items() if gone not in p.parents} == {
        p: v for p, v in before.items() if gone not in p.parents
    }
    # and it flags the regression
    kinds = {f.kind for f in fourth.flags}
    assert {"metric_grew", "order_dropped", "slower"} <= kinds
    grew = {(f.variant, f.dx) for f in fourth.flags if f.kind == "metric_grew"}
    assert grew == {(v, dx) for v in TWO_VARIANTS.variants for dx in (0.04, 0.02)}
    assert all(f.metric == "pressure_profile.relative_l2" for f in fourth.flags if f.kind == "metric_grew")
    assert fourth.exit_code == 1
    report = (tmp_path / "nightly" / "REPORT.md").read_text(encoding="utf-8")
    flags_part = report.split("## Nightly regressions")[1].split("## Nightly history")[0]
    assert f"{len(fourth.flags)} regressions and 0 failing runs" in flags_part
    assert flags_part.count("| metric_grew | tiny_tank |") == 4
    assert "reference_sph@delta_half" in flags_part
    assert "figures/extra/nightly_trend_tiny_tank.png" in report
    assert (tmp_path / "nightly" / "figures" / "extra" / "nightly_trend_tiny_tank.png").stat().st_size > 0
    assert (tmp_path / "nightly" / "runs" / "tiny_tank").is_dir()  # the report leaves the runs alone


def test_a_failing_task_is_an_entry_and_the_others_finish(tiny: Path, tmp_path: Path, client):
    # a planted defect the variants schema refuses on loading; built unvalidated, it must fail at run time
    variants = VariantTable.model_construct(
        solvers=["reference_sph"], variants={"default": {}, "bad_kernel": {"kernel": "quartic_spline"}}
    )
    result = _run(tiny, tmp_path, client, day=1, variants=variants)
    by_variant = {(r.variant, r.dx): r for r in result.records}
    assert len(by_variant) == 4
    for dx in (0.04, 0.02):
        assert by_variant[("default", dx)].status == "ok"
        bad = by_variant[("bad_kernel", dx)]
        assert bad.status == "failed"
        assert "invalid variant override" in bad.reason and "kernel" in bad.reason
    assert result.exit_code == 1
    rows = result.rows[result.rows["variant"] == "bad_kernel"]
    assert len(rows) == 4 and set(rows["verdict"]) == {"error"}
    assert rows["detail"].str.contains("kernel").all()
    # the next nightly, with the variant fixed, resumes: only the failed runs run; compared with a
    # pinned baseline (a copy of that first nightly), nothing regressed
    baseline = tmp_path / "baseline.csv"
    shutil.copy(tmp_path / "history" / "history.csv", baseline)
    fixed = VariantTable(
        solvers=["reference_sph"], variants={"default": {}, "bad_kernel": {"kernel": "cubic_spline"}}
    )
    quiet = Thresholds(wall_floor_s=60.0)  # wall times of sub-second runs are noise
    again = _run(tiny, tmp_path, client, day=2, variants=fixed, baseline=baseline, thresholds=quiet)
    assert "pinned baseline" in again.compared_with and again.flags == []
    assert {(r.variant, r.reused, r.status) for r in again.records} == {
        ("default", True, "ok"),
        ("bad_kernel", False, "ok"),
    }
    assert again.exit_code == 0


def test_a_run_that_times_out_is_retried_once_then_fails(tiny: Path, tmp_path: Path):
    out = execute_task(_task(tiny).wire(), timeout_s=0.2, retries=1)
    assert out["attempts"] == 2 and out["timed_out"]
    assert out["record"]["status"] == "failed"
    assert out["record"]["reason"].count("timed out after 0.2 s") == 2


def test_plan_skips_variants_equal_to_the_case_numerics(tiny: Path, tmp_path: Path):
    tasks, notes = plan_nightly([tiny], variants=load_variants(), ladder="default")
    names = sorted({t.variant for t in tasks})
    # the tiny case is wendland_c2 / adami / Fourtakas delta-SPH: those variants are its default
    assert names == ["cubic_spline", "default", "delta_off", "dynamic"]
    assert sum("is the case's own numerics" in n for n in notes) == 3
    assert all(t.solver == "reference_sph" for t in tasks)
    text = describe_plan(tasks, notes, tmp_path / "runs")
    assert text.count("to run") == len(tasks) == 8
    assert '{"kernel": "cubic_spline"}' in text


def _rows(**kw) -> pd.DataFrame:
    base = {
        "nightly_id": "2030-01-01T02:00:00Z",
        "date": "2030-01-01T02:00:00Z",
        "git_commit": "abc",
        "case": "c",
        "solver": "reference_sph",
        "variant": "default",
        "dx": 0.02,
        "check": "k",
        "metric": "k.relative_l2",
        "value": 0.01,
        "tolerance": 0.05,
        "verdict": "pass",
        "observed_order": 1.2,
        "expected_order": 1.0,
        "gci_fine": 0.1,
        "wall_time_s": 10.0,
        "run_status": "ok",
        "reused": False,
        "detail": "",
    }
    return pd.DataFrame([{**base, **kw}], columns=list(HISTORY_COLUMNS))


@pytest.mark.parametrize(
    ("change", "kind"),
    [
        ({"value": 0.06, "verdict": "fail"}, "now_fails"),
        ({"value": 0.03}, "metric_grew"),
        ({"observed_order": 0.8}, "order_dropped"),
        ({"observed_order": float("nan")}, "order_dropped"),
        ({"wall_time_s": 16.0}, "slower"),
    ],
)
def test_each_regression_rule_flags(change, kind):
    flags = detect_regressions(_rows(**change), _rows())
    assert [f.kind for f in flags] == [kind]


@pytest.mark.parametrize(
    "change",
    [
        {"value": 0.012},  # +20 %: inside the 25 % margin
        {"value": 0.001},  # better
        {"observed_order": 0.95},  # a drop of 0.25 < 0.3
        {"wall_time_s": 14.0},  # x1.4 < x1.5
        {"variant": "dynamic", "value": 1.0, "verdict": "fail"},  # no previous row to compare with
    ],
)
def test_changes_within_the_margins_are_not_flagged(change):
    assert detect_regressions(_rows(**change), _rows()) == []


def test_round_off_growth_below_the_tolerance_floor_is_not_flagged():
    prev = _rows(value=1e-16, tolerance=1e-12, metric="m.max_abs", check="m")
    now = _rows(value=3e-16, tolerance=1e-12, metric="m.max_abs", check="m")
    assert detect_regressions(now, prev) == []


def test_history_appends_atomically_and_reads_with_pandas(tmp_path: Path):
    append_history(_rows(), tmp_path)
    append_history(_rows(nightly_id="2030-01-02T02:00:00Z", value=0.02), tmp_path)
    df = pd.read_csv(tmp_path / "history.csv")
    assert len(df) == 2 and list(df.columns) == list(HISTORY_COLUMNS)
    assert list(latest_nightly(df)["value"]) == [0.02]
    assert list(latest_nightly(df, before="2030-01-02T02:00:00Z")["value"]) == [0.01]
    assert [p.name for p in tmp_path.iterdir()] == ["history.csv"]  # no temporary file left


def test_cli_dry_run_prints_the_graph(tiny: Path, tmp_path: Path, capsys):
    parser = argparse.ArgumentParser(prog="sphval")
    add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(
        ["nightly", "--cases", str(tiny), "--variants", "default", "dynamic", "--ladder", "default"]
        + ["--out", str(tmp_path / "n"), "--dry-run"]
    )
    assert args.func(args) == 0
    err = capsys.readouterr().err
    assert "4 independent run tasks" in err and "dynamic dx=0.02" in err
    assert not (tmp_path / "n").exists()
    args = parser.parse_args(["nightly", "--cases", str(tiny), "--variants", "nonsense", "--dry-run"])
    assert args.func(args) == 2


def test_task_records_are_small(tiny: Path, tmp_path: Path):
    out = execute_task(_task(tiny, "bad", {"boundary": "mirror"}).wire(), timeout_s=60.0)
    assert out["attempts"] == 0 and "boundary" in out["record"]["reason"]
    assert len(json.dumps(out)) < 2000


def test_the_shipped_variants_file_validates_and_differs_from_default_in_one_field():
    table = load_variants()
    assert table.variants["default"] == {} and table.solvers == ["reference_sph"]
    assert all(len(over) == 1 for name, over in table.variants.items() if name != "default")


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("solvers: [reference_sph]\nvariants: {default: {}, k: {kernel: quartic}}", "variants.k.kernel"),
        ("solvers: [reference_sph]\nvariants: {default: {}, k: {cfl_number: 0.2}}", "variants.k.cfl_number"),
        ("solvers: [reference_sph]\nvariants: {default: {}, k: {cfl: -1}}", "variants.k.cfl"),
        (
            "solvers: [reference_sph]\nvariants: {default: {}, d: {delta_sph: {kind: none, coef: 1}}}",
            "variants.d.delta_sph.coef",
        ),
        ("solvers: [reference_sph]\nvariants: {k: {kernel: cubic_spline}}", "variants.default"),
        ("solvers: [no_such_solver]\nvariants: {default: {}}", "solvers"),
        ("solvers: [reference_sph]\nvariants: {default: {}}\nextra: 1", "extra"),
    ],
)
def test_a_bad_variants_file_is_refused_naming_file_and_field(
    tiny: Path, tmp_path: Path, text, field, capsys
):
    bad = tmp_path / "variants.yaml"
    bad.write_text(text, encoding="utf-8")
    with pytest.raises(VariantsError) as err:
        load_variants(bad)
    assert f"{bad}: {field}:" in str(err.value)
    parser = argparse.ArgumentParser(prog="sphval")
    add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["nightly", "--cases", str(tiny), "--variants-file", str(bad), "--dry-run"])
    assert args.func(args) == 2
    assert f"{bad}: {field}:" in capsys.readouterr().err


def test_nothing_below_the_command_line_imports_it():
    import ast

    import validation

    root = Path(validation.__file__).parent
    clis = {"validation.cli.main", "validation.cli.nightly", "validation.cli.export", "validation.cli.bench"}
    for path in [*sorted((root / "studies" / "nightly").glob("*.py")), root / "studies" / "export.py"]:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        imported |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert not imported & clis, f"{path} imports {imported & clis}"


def test_a_worker_with_another_solver_version_refuses_the_task(tiny: Path):
    task = _task(tiny)
    wire = task.wire() | {"solver_version": "0.0.0+elsewhere"}
    assert "case_path" not in wire  # a worker never gets a path of the client's
    out = execute_task(wire, timeout_s=60.0)
    assert out["attempts"] == 0 and out["record"]["status"] == "failed"
    assert "0.0.0+elsewhere" in out["record"]["reason"] and "same version" in out["record"]["reason"]
