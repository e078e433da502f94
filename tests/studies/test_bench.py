"""Smoke tests of the benchmark harness (no timing assertions: a benchmark is never timed in a test)."""

import json

import validation.studies.bench as bench
from validation.studies.bench import BenchOptions, dx_for_particles, run_bench, steps_to_time
from validation.studies.bench_profile import STAGES


def test_dx_for_particles_fills_the_column_exactly():
    for n in (5_000, 20_000, 80_000, 300_000):
        dx = dx_for_particles(n)
        k = round(1.0 / dx)
        assert abs(2 * k * k - n) / n < 0.01


def test_steps_to_time_is_steps_times_the_acoustic_step():
    assert steps_to_time(10, 0.02, 1.5, 0.2, 30.0) == 10 * 0.2 * 1.5 * 0.02 / 30.0


def test_bench_runs_reference_alone_and_reports_pysph_unavailable(tmp_path, monkeypatch):
    real = bench.solver_available

    def no_pysph(name):
        return (
            (False, "PySPH is not installed: pip install -e .[peers]")
            if name != "reference_sph"
            else real(name)
        )

    monkeypatch.setattr(bench, "solver_available", no_pysph)
    lines = []
    options = BenchOptions(
        sizes=(200,), repeats=1, threads=(1,), t_end=0.002, gate_cells=20, gate_t_end=0.05, out_dir=tmp_path,
        gate_dx=0.1, gate_sph_t_end=0.002, bandwidth=False, profile_size=800, profile_calls=2,
        external_peers=(),
    )  # fmt: skip
    doc = run_bench(options, log=lines.append)
    assert "pysph: unavailable (PySPH is not installed: pip install -e .[peers])" in lines
    assert any(n.startswith("pysph: unavailable (") for n in doc["notes"])
    on_disk = json.loads((tmp_path / "bench.json").read_text())
    assert set(on_disk) >= {"created", "machine", "tables", "figures", "notes", "raw"}
    from validation.results.provenance import git_commit
    from validation.runs.store import code_digest

    assert on_disk["machine"]["run_code_digest"] == code_digest()  # the code it timed
    assert on_disk["machine"]["git_commit"] == git_commit()
    assert (tmp_path / "bench.png").stat().st_size > 0
    runs = on_disk["raw"]["runs"]
    assert [(r["case"], r["solver"]) for r in runs] == [
        ("dam_break", "reference_sph"),
        ("gate_transfer", "reference_sph"),
    ]
    assert all(r["stop_reason"] == "t_end" and r["n_steps"] > 0 for r in runs)
    assert all(r["rss_peak_kb"] >= r["rss_base_kb"] > 0 for r in runs)
    assert runs[1]["n_particles"] > runs[1]["n_fluid"] + 800  # the gate's 800 particles are in the run
    ratios = on_disk["ratios"]
    assert [(r["case"], r["peer_config"]) for r in ratios] == [
        ("dam_break", "adapter"),
        ("dam_break", "stock"),
        ("gate_transfer", "adapter"),
        ("gate_transfer", "stock"),
    ]
    assert all(r["peer_status"].startswith("unavailable: PySPH is not installed") for r in ratios)
    assert all(r["ratio"] is None and r["reference_s"] > 0 for r in ratios)
    assert set(ratios[0]) == {
        "case",
        "particles",
        "threads",
        "peer_config",
        "reference_s",
        "peer_s",
        "ratio",
        "peer_status",
    }
    summary = on_disk["raw"]["summary"][0]
    assert summary["particle_steps_per_s"] > 0 and summary["pair_interactions_per_s"] > 0
    assert [g["backend"] for g in on_disk["raw"]["gate"]] == ["fipy", "numpy"]
    assert [r["stage"] for r in on_disk["profile"]] == list(STAGES)  # the stage profile at 800 fluid
    assert on_disk["profile_summary"]["n_fluid"] == 800 and on_disk["profile_summary"]["calls"] == 2
    assert on_disk["tables"][-2]["title"].startswith("Profile:")
    assert on_disk["tables"][-1]["title"].startswith("The rate loop's terms")
    assert [r["variant"] for r in on_disk["profile_terms"]][0] == "as configured"


def test_a_failing_worker_is_recorded_not_raised():
    result = bench.measure({"solver": "reference_sph", "dx": -1.0, "t_end": 0.01, "threads": 1}, 120.0)
    assert "error" in result and result["solver"] == "reference_sph"


def test_plan_alternates_solvers_and_limits_pysph_sizes():
    options = BenchOptions(sizes=(5_000, 300_000), repeats=2, threads=(1,), pysph_max=80_000, gate_dx=None)
    specs = bench.plan(options, {s: (True, "") for s in bench.SOLVERS})
    small = [s["solver"] for s in specs if s["dx"] == dx_for_particles(5_000)]
    assert small == ["reference_sph", "pysph", "pysph_stock"] * 2
    large = [s for s in specs if s["dx"] == dx_for_particles(300_000)]
    assert {s["solver"] for s in large} == {"reference_sph"}
    assert large[0]["t_end"] < options.t_end


def test_plan_adds_the_gate_case_with_both_solvers_and_not_the_stock_peer():
    options = BenchOptions(sizes=(5_000,), repeats=1, threads=(1, 2), gate_repeats=2)
    specs = bench.plan(options, {s: (True, "") for s in bench.SOLVERS})
    gate = [s for s in specs if s.get("case") == "gate_transfer"]
    assert [(s["solver"], s["threads"]) for s in gate] == [
        (solver, threads) for threads in (1, 2) for _ in range(2) for solver in ("reference_sph", "pysph")
    ]
    assert all(s["dx"] == 0.02 and s["t_end"] == 3.0 for s in gate)
    no_gate = bench.plan(BenchOptions(sizes=(5_000,), gate_dx=None), {s: (True, "") for s in bench.SOLVERS})
    assert {s["case"] for s in no_gate} == {"dam_break"}


def _fake_measure(spec, timeout_s):
    """A measurement without running anything: PySPH 6x (adapter) and 2.5x (stock) the reference's time; on
    the gate the adapter's PySPH crashes at t = 1.2 s with 2 threads."""
    gate = spec.get("case") == "gate_transfer"
    if gate and spec["solver"] == "pysph" and spec["threads"] == 2:
        return {**spec, "error": "exit -11: Segmentation fault", "t_reached": 1.2}
    step = {"reference_sph": 1.0, "pysph": 6.0, "pysph_stock": 2.5}[spec["solver"]] * (10.0 if gate else 1.0)
    n = 4371 if gate else 1200
    return {**spec, "compile_s": 0.5, "compile_cached_s": 0.01, "step_s": step / spec["threads"],
            "n_steps": 100, "dt_median": 1e-4, "dt_min": 1e-4, "n_particles": n, "n_fluid": n // 2,
            "evaluations_per_step": 1 if spec["solver"] == "reference_sph" else 2, "stop_reason": "t_end",
            "t_reached": spec["t_end"], "rss_base_kb": 1000, "rss_peak_kb": 1500}  # fmt: skip


def test_the_ratios_table_with_a_mocked_peer(tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "measure", _fake_measure)
    monkeypatch.setattr(bench, "solver_available", lambda name: (True, ""))
    options = BenchOptions(
        sizes=(200,),
        repeats=2,
        threads=(1, 2),
        gate_cells=0,
        out_dir=tmp_path,
        bandwidth=False,
        profile_size=None,
        external_peers=(),
    )
    doc = run_bench(options, log=lambda msg: None)
    assert "profile" not in doc and "profile_summary" not in doc  # profile_size None: no profile
    rows = json.loads((tmp_path / "bench.json").read_text())["ratios"]
    assert rows == doc["ratios"]
    table = [
        (r["case"], r["threads"], r["peer_config"], r["ratio"], r["peer_status"].split(":")[0]) for r in rows
    ]
    assert table == [
        ("dam_break", 1, "adapter", 6.0, "ok"),
        ("dam_break", 1, "stock", 2.5, "ok"),
        ("dam_break", 2, "adapter", 6.0, "ok"),
        ("dam_break", 2, "stock", 2.5, "ok"),
        ("gate_transfer", 1, "adapter", 6.0, "ok"),
        ("gate_transfer", 1, "stock", None, "not run on the gate case"),
        ("gate_transfer", 2, "adapter", None, "crashed at t=1.2 s of 3 s"),
        ("gate_transfer", 2, "stock", None, "not run on the gate case"),
    ]
    assert rows[6]["peer_status"].endswith("exit -11: Segmentation fault") and rows[6]["peer_s"] is None
    assert [r["particles"] for r in rows] == [1200] * 4 + [4371] * 4
    assert rows[4]["reference_s"] == 10.0 and rows[4]["peer_s"] == 60.0
    first = doc["tables"][0]
    assert first["columns"][:3] == ["case", "particles", "dx [m]"] and len(first["rows"]) == len(rows)
    assert any("gate case (gate_transfer)" in n for n in doc["notes"])
    assert any(n.startswith("failed: gate_transfer pysph dx=0.02 threads=2") for n in doc["notes"])


def _summary(solver, step_s, stop="t_end", t_reached=0.5):
    return {"dx": 0.02, "solver": solver, "threads": 1, "n_particles": 6000, "t_end": 0.5, "n_steps": 10,
            "step_s": step_s, "stop_reason": stop, "t_reached": t_reached}  # fmt: skip


def test_ratios_give_a_ratio_only_when_both_solvers_reached_the_end():
    specs = [{"dx": 0.02, "solver": s, "threads": 1} for s in ("reference_sph", "pysph", "pysph_stock")]
    available = {s: (True, "") for s in bench.SOLVERS}
    runs = [_summary("reference_sph", 2.0), _summary("pysph", 9.0), _summary("pysph_stock", 4.0)]
    ok = bench.ratio_rows(runs, [], specs, available)
    assert [(r["peer_config"], r["ratio"], r["peer_status"]) for r in ok] == [
        ("adapter", 4.5, "ok"),
        ("stock", 2.0, "ok"),
    ]
    stopped = _summary("pysph_stock", 3.0, stop="time step collapsed", t_reached=0.36)
    crashed = {"dx": 0.02, "solver": "pysph", "threads": 1, "error": "exit -11: ", "t_reached": 0.2}
    rows = bench.ratio_rows([_summary("reference_sph", 2.0), stopped], [crashed], specs, available)
    assert rows[0]["ratio"] is None and rows[0]["peer_status"].startswith("crashed at t=0.2 s of 0.5 s")
    assert rows[1]["ratio"] is None and rows[1]["peer_status"].startswith("stopped at t=0.36 s of 0.5 s")
    not_run = bench.ratio_rows([_summary("reference_sph", 2.0)], [], specs[:1], available)
    assert all(r["peer_status"].startswith("not run at this size") for r in not_run)


def test_fixed_step_sizes_scale_the_peer_to_the_reference_time_and_targets_are_rows(tmp_path, monkeypatch):
    monkeypatch.setattr(bench, "measure", _fake_measure)
    monkeypatch.setattr(bench, "solver_available", lambda name: (True, ""))
    options = BenchOptions(sizes=(80_000,), threads=(1, 2), gate_dx=None, gate_cells=0, out_dir=tmp_path,
                           steps=2_000, pysph_steps=100, bandwidth=False, profile_size=None,
                           external_peers=())  # fmt: skip
    specs = bench.plan(options, {s: (True, "") for s in bench.SOLVERS})
    t_ref = {s["t_end"] for s in specs if s["solver"] == "reference_sph"}
    t_peer = {s["t_end"] for s in specs if s["solver"] != "reference_sph"}
    assert len(t_ref) == len(t_peer) == 1 and abs(t_ref.pop() / t_peer.pop() - 20.0) < 1e-9
    assert len(specs) == 2 * 3  # large_repeats = 1 per thread count
    doc = run_bench(options, log=lambda msg: None)
    ratios = doc["ratios"]
    # the fake peer takes 6x (adapter) the reference's stepping time for a 20x shorter physical time
    assert [r["ratio"] for r in ratios] == [120.0, 50.0, 120.0, 50.0]
    targets = {(t["target"], t["threads"], t["peer_config"]): t for t in doc["targets"]}
    assert targets[("time_to_solution_ratio", 1, "adapter")]["pass"] is True
    assert targets[("two_thread_efficiency", 2, "")]["value"] == 1.0  # the fake halves the time on 2 threads
    assert targets[("two_thread_efficiency", 2, "")]["pass"] is True
    assert {t["target"] for t in doc["targets"]} == {"time_to_solution_ratio", "two_thread_efficiency"}
    assert len(doc["roofline"]) == 2 and all(r["pair_GFlops"] >= 0 for r in doc["roofline"])


def test_targets_fail_and_flag_missing_figures():
    summary = [
        {"case": "dam_break", "solver": "reference_sph", "n_particles": 23_426, "threads": threads,
         "step_s": step, "ns_per_particle_step": ns}
        for threads, step, ns in ((1, 10.0, 300.0), (2, 6.0, 180.0))
    ]  # fmt: skip
    ratios = [{"case": "dam_break", "particles": 23_426, "threads": 1, "peer_config": "stock", "ratio": None,
               "peer_status": "crashed at t=0.36 s of 0.5 s: exit -11"}]  # fmt: skip
    profile = {"summary": {"particles": 23_426, "rate_loop_ns_per_particle_1_thread": 151.0}}
    rows = {r["target"]: r for r in bench.target_rows(summary, ratios, profile)}
    assert rows["ns_per_particle_step"]["pass"] is False and rows["ns_per_particle_step"]["value"] == 300.0
    assert rows["rate_loop_ns_per_particle"]["pass"] is False  # 151 > 150
    assert rows["two_thread_efficiency"]["pass"] is False  # 10 / (2 x 6) = 0.83 < 0.85
    assert rows["time_to_solution_ratio"]["pass"] is None
    assert rows["time_to_solution_ratio"]["value"].startswith("crashed")
    adapter = [{**ratios[0], "peer_config": "adapter", "ratio": 7.9}, {**ratios[0], "ratio": 7.9}]
    both = bench.target_rows(summary, adapter)
    passed = {r["peer_config"]: r["pass"] for r in both if r["target"] == "time_to_solution_ratio"}
    assert passed == {"adapter": False, "stock": True}  # >= 8 against the adapter's PySPH, >= 5 the stock


def test_stream_triad_reports_a_bandwidth():
    out = bench.stream_triad(n=100_000, repeats=2)
    assert out["triad_1_thread_GBps"] > 0 and out["triad_all_threads_GBps"] > 0
