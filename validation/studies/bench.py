"""Throughput side by side: the reference solver against PySPH on the 2D dam break (``sphval bench``).

The headline is time to solution: the ``dam_break`` case's geometry at the same dx, to the same physical
time, with each solver's own stable time step (both dt and step counts are reported), the same particles
(``build_setup`` of the reference adapter) and number of threads (1, and all cores: numba's
``NUMBA_NUM_THREADS`` for the reference solver, OpenMP with ``OMP_NUM_THREADS`` for PySPH), and
``OMP_WAIT_POLICY=passive`` for all. Small sizes run to ``t_end`` (0.5 s by default); sizes above
``full_time_max`` fluid particles run the physical time of a fixed number of acoustic steps (2,000 by
default, t = steps cfl h / c0). Runs alternate A B C A B C so that drift on a shared machine cancels;
JIT/code-generation time is measured apart from the stepping time.

Two PySPH configurations are peers (``PEER_CONFIGS``): ``adapter``, PySPH as ``validation.solvers.
pysph_adapter`` configures it to match the reference solver (Adami walls, EPEC, the case's kernel and
alpha), and ``stock``, PySPH's own ``dam_break_2d`` example settings (``WCSPHScheme``, dynamic walls,
Wendland kernel, PEC; ``validation.solvers.pysph_stock``) on the same particles. A peer that stops early or
crashes is reported with its reason and the time it reached, never with a ratio.

Every measurement runs in a fresh subprocess (``python -m validation.studies.bench --worker``), which first
compiles on a tiny run (so that the compilers' memory is not counted), then reads its resident-set high-water
mark
(``getrusage(RUSAGE_SELF).ru_maxrss``) as the baseline, runs, and reads it again: the difference over the
particle count is the peak memory per particle. (``RUSAGE_CHILDREN`` in the parent would be the maximum over
all children so far, not the run's own.)

Derived figures, per size: particle-steps per second = n_particles n_steps / stepping time; pair interactions
per second = n_pairs n_evaluations / stepping time, with n_pairs the ordered fluid-neighbour pairs (i fluid,
j any particle, |r_ij| < kernel support) of the initial lattice and n_evaluations the rate evaluations (1 per
step for the reference's symplectic scheme, 2 for PySPH's EPEC and PEC); cost per particle-step = its
inverse. The medians of the repeats are reported. ``bench.json`` keeps the flat table ``ratios`` (one row
per case, size, thread count and peer configuration; ``docs/bench.md``) for scripts.

The gate case (``gate_transfer``, the suite's own case) is timed too: time to solution to t = 3 s at the
case's dx = 0.02 m (``gate_dx``, ``gate_sph_t_end``), the reference solver against PySPH as the adapter
configures it, on the same particles (fluid, walls and the moving gate), ``gate_repeats`` times per thread
count; PySPH's stock configuration has no moving body, so its row says so. The FiPy shallow-water solver's
time for the gate case (400 cells to t = 10 s, backends "fipy" and "numpy") completes the picture.

>>> dx_for_particles(20_000)
0.01
>>> round(steps_to_time(100, 0.01, 1.3, 0.25, 62.64), 6)
0.005188
"""

from __future__ import annotations

import json
import math
import os
import platform
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from reference_solver import run
from reference_solver.kernels import KERNEL_RADIUS
from validation.case import CASES_DIR, load_case
from validation.results import provenance
from validation.results.atomic import write_json
from validation.runs.store import code_digest
from validation.schema.geometry import gate_opening
from validation.solvers.pysph_adapter import simulate
from validation.solvers.pysph_stock import simulate_stock
from validation.solvers.reference_sph import build_config, build_setup
from validation.solvers.swe import GateSpec, SWEProblem, run_swe
from validation.solvers.swe_fipy import initial_depth
from validation.studies.bench_external import EXTERNAL_PEERS, external_rows
from validation.studies.bench_profile import measure_profile, profile_table, terms_table
from validation.studies.bench_tables import (  # noqa: F401 - the bench tables are part of the interface
    CASE,
    GATE_CASE,
    GATE_SOLVERS,
    NO_GATE,
    PEER_CONFIGS,
    SOLVERS,
    TARGETS,
    build_tables,
    case_of,
    plot,
    ratio_rows,
    roofline,
    summarise,
    target_rows,
)

DEFAULT_SIZES = (5_000, 20_000, 80_000, 300_000)
"""Target fluid particle counts of the dam break (the column is 1 m x 2 m: n = 2 / dx^2)."""

BENCH_DIR = Path("reports") / "bench"


def dx_for_particles(n_target: int) -> float:
    """Spacing [m] whose cell-centred lattice fills the 1 m x 2 m column with about ``n_target`` particles.

    The spacing is 1 / k m with k whole, so that the column holds k x 2k = 2 k^2 particles exactly.
    """
    k = max(4, round(math.sqrt(n_target / 2.0)))
    return round(1.0 / k, 12)


def steps_to_time(n_steps: int, dx: float, h_over_dx: float, cfl: float, c0: float) -> float:
    """Physical time [s] of ``n_steps`` acoustic steps dt = cfl h / c0 (a fixed-step run for large sizes)."""
    return n_steps * cfl * h_over_dx * dx / c0


@dataclass
class BenchOptions:
    """What to measure: sizes, repeats, thread counts, physical time and fixed steps."""

    sizes: tuple[int, ...] = DEFAULT_SIZES
    repeats: int = 2
    threads: tuple[int, ...] = field(default_factory=lambda: tuple(sorted({1, os.cpu_count() or 1})))
    t_end: float = 0.5
    full_time_max: int = 10_000
    """Sizes up to this many fluid particles run to ``t_end``; larger ones the time of ``steps`` steps."""
    steps: int = 2_000
    pysph_max: int = 300_000
    pysph_steps: int = 100
    """At the fixed-step sizes PySPH runs the physical time of this many acoustic steps, and its stepping
    time is scaled to the reference's physical time (``ratio_rows``)."""
    large_repeats: int = 1
    """Repeats at the fixed-step sizes (``repeats`` at the small ones)."""
    gate_cells: int = 400
    gate_t_end: float = 10.0
    gate_dx: float | None = 0.02
    """Spacing [m] of the SPH gate-case timing (None: no SPH gate timing)."""
    gate_sph_t_end: float = 3.0
    gate_repeats: int = 1
    out_dir: Path = BENCH_DIR
    timeout_s: float = 1800.0
    bandwidth: bool = True
    """Measure the memory bandwidth (``stream_triad``) before the runs."""
    profile_size: int | None = 20_000
    """Fluid particles (``dx_for_particles``) of the stage profile on 1 and 2 threads
    (``validation.studies.bench_profile``); None: no profile."""
    profile_calls: int = 20
    """Timed calls per stage and thread count of the profile (median reported)."""
    external_peers: tuple[str, ...] = EXTERNAL_PEERS
    """Declared external solvers timed beside the reference (``validation.studies.bench_external``)."""


# ----------------------------------------------------------------------------------------------- worker


def _rss_kb() -> int:
    import resource

    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


def _run_reference(case: Any, dx: float, t_end: float, threads: int) -> dict[str, Any]:

    def once(spacing: float, t: float) -> Any:
        config = build_config(case, case.numerics, spacing, t)
        config.output_dt = t
        config.snapshot_times = ()
        config.n_threads = threads
        return run(build_setup(case, spacing), config)

    warm = once(0.1, steps_to_time(2, 0.1, case.numerics.h_over_dx, case.numerics.cfl, case.c0))
    base = _rss_kb()
    res = once(dx, t_end)
    return {
        "compile_s": warm.compile_time_s,
        "compile_cached_s": res.compile_time_s,
        "step_s": res.wall_time_s,
        "n_steps": res.n_steps,
        "dt_median": res.dt_median,
        "dt_min": res.dt_min,
        "n_particles": res.n_particles,
        "n_fluid": res.n_fluid,
        "evaluations_per_step": 1,
        "stop_reason": res.stop_reason,
        "t_reached": float(res.time[-1]) if res.time.size else 0.0,
        "rss_base_kb": base,
        "rss_peak_kb": _rss_kb(),
    }


def _run_pysph(case: Any, dx: float, t_end: float, threads: int) -> dict[str, Any]:

    openmp = threads > 1
    warm = simulate(case, 0.1, 1e-3, openmp=openmp, sample=False)
    base = _rss_kb()
    res = simulate(case, dx, t_end, openmp=openmp, sample=False)
    return {
        "compile_s": warm.compile_time_s,
        "compile_cached_s": res.compile_time_s,
        "step_s": res.wall_time_s,
        "n_steps": res.n_steps,
        "dt_median": res.dt_median,
        "dt_min": res.dt_min,
        "n_particles": res.n_particles,
        "n_fluid": res.n_fluid,
        "evaluations_per_step": 2,
        "stop_reason": res.stop_reason,
        "t_reached": float(res.time[-1]) if res.time.size else 0.0,
        "rss_base_kb": base,
        "rss_peak_kb": _rss_kb(),
    }


def _run_pysph_stock(case: Any, dx: float, t_end: float, threads: int) -> dict[str, Any]:

    def progress(t: float, step: int) -> None:
        print(f"progress t={t:.6g} step={step}", file=sys.stderr, flush=True)

    openmp = threads > 1
    simulate_stock(case, 0.1, 1e-3, openmp=openmp)
    base = _rss_kb()
    res = simulate_stock(case, dx, t_end, openmp=openmp, progress=progress)
    return {**res, "rss_base_kb": base, "rss_peak_kb": _rss_kb()}


RUNNERS = {"reference_sph": _run_reference, "pysph": _run_pysph, "pysph_stock": _run_pysph_stock}


def worker(spec: dict[str, Any]) -> dict[str, Any]:
    """One measurement, in this process: ``spec`` = {case, solver, dx, t_end, threads}; the raw numbers.

    ``case`` defaults to the dam break.
    """

    case = load_case(CASES_DIR / f"{spec.get('case', CASE)}.yaml")
    run = RUNNERS[spec["solver"]]
    return {**spec, **run(case, float(spec["dx"]), float(spec["t_end"]), int(spec["threads"]))}


def measure(spec: dict[str, Any], timeout_s: float) -> dict[str, Any]:
    """Run :func:`worker` in a fresh subprocess with the thread settings of ``spec``; never raises."""
    env = dict(os.environ)
    threads = str(int(spec["threads"]))
    env.update(NUMBA_NUM_THREADS=threads, OMP_NUM_THREADS=threads, OMP_WAIT_POLICY="passive")
    cmd = [sys.executable, "-m", "validation.studies.bench", "--worker", json.dumps(spec)]
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return {**spec, "error": f"timed out after {timeout_s:g} s"}
    elapsed = time.perf_counter() - start
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        tail = [
            ln for ln in (proc.stderr or proc.stdout).strip().splitlines() if not ln.startswith("progress")
        ]
        reached = [ln.split()[1][2:] for ln in proc.stderr.splitlines() if ln.startswith("progress t=")]
        return {
            **spec,
            "error": f"exit {proc.returncode}: {' | '.join(tail[-3:])}",
            "t_reached": float(reached[-1]) if reached else math.nan,
        }
    return {**json.loads(lines[-1]), "process_s": elapsed}


# ------------------------------------------------------------------------------------------- analysis


def count_pairs(dx: float, case_name: str = CASE) -> tuple[int, int]:
    """(ordered fluid-neighbour pairs within the kernel support, fluid count) of a case at ``dx``.

    The neighbours are every particle at t = 0: fluid, walls and moving bodies.
    """
    from scipy.spatial import cKDTree

    case = load_case(CASES_DIR / f"{case_name}.yaml")
    setup = build_setup(case, dx)
    radius = KERNEL_RADIUS[case.numerics.kernel] * case.numerics.h_over_dx * dx
    fluid = np.column_stack([setup.fluid.x, setup.fluid.y])
    solids = [np.column_stack([setup.walls.x, setup.walls.y])] if setup.walls is not None else []
    solids += [np.column_stack([b.x, b.y]) for b in setup.bodies]
    every = cKDTree(np.vstack([fluid, *solids]))
    counts = every.query_ball_point(fluid, radius * (1.0 - 1e-9), return_length=True)
    return int(np.sum(counts) - fluid.shape[0]), fluid.shape[0]


def solver_available(name: str) -> tuple[bool, str]:
    """Whether a solver of the bench can run here, and if not, why."""
    if name in PEER_CONFIGS:
        from validation.solvers.pysph_adapter import PySPHAdapter

        return PySPHAdapter().available()
    return True, ""


def gate_timing(cells: int, t_end: float) -> list[dict[str, Any]]:
    """Wall time of the FiPy shallow-water solver (both backends) on the gate case, ``cells`` cells."""

    case = load_case(CASES_DIR / "gate_transfer.yaml")
    tank, body = case.tanks[0], case.moving_bodies[0]
    x_min, x_max = tank.origin[0], tank.origin[0] + tank.size[0]
    faces = np.linspace(x_min, x_max, cells + 1)
    problem = SWEProblem(
        x_min=x_min,
        x_max=x_max,
        n_cells=cells,
        h_initial=initial_depth(case, faces),
        gravity=case.gravity,
        t_end=t_end,
        output_dt=case.probes.output_dt,
        gate=GateSpec(
            x=body.origin[0] + 0.5 * body.size[0], opening=gate_opening(case), thickness=body.size[0]
        ),
        rho0=case.fluid.rho0,
    )
    rows = []
    for backend in ("fipy", "numpy"):
        start = time.perf_counter()
        res = run_swe(problem, backend=backend)
        rows.append(
            {
                "backend": backend,
                "cells": cells,
                "t_end": t_end,
                "wall_s": time.perf_counter() - start,
                "n_steps": res.n_steps,
                "stop_reason": res.stop_reason,
            }
        )
    return rows


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return []


# ------------------------------------------------------------------------------------ machine, targets

TRIAD_BYTES_PER_ELEMENT = 24
"""Bytes a STREAM triad a_i = b_i + s c_i moves per element (two reads, one write; McCalpin 1995)."""


def stream_triad(n: int = 10_000_000, repeats: int = 5) -> dict[str, float]:
    """Memory bandwidth [GB/s] of a STREAM triad (McCalpin 1995) over ``n`` doubles, the best of
    ``repeats``, on one thread and on all of numba's threads: the machine's roofline for
    :data:`DRAM_BYTES_PER_PARTICLE_STEP`."""
    from numba import njit, prange

    @njit
    def triad(a: np.ndarray, b: np.ndarray, c: np.ndarray, scalar: float) -> None:
        for i in range(a.size):
            a[i] = b[i] + scalar * c[i]

    @njit(parallel=True)
    def triad_parallel(a: np.ndarray, b: np.ndarray, c: np.ndarray, scalar: float) -> None:
        for i in prange(a.size):
            a[i] = b[i] + scalar * c[i]

    import numba

    a, b, c = np.zeros(n), np.ones(n), np.full(n, 2.0)
    out = {"array_doubles": float(n), "threads_all": float(numba.get_num_threads())}
    for name, fn in (("triad_1_thread_GBps", triad), ("triad_all_threads_GBps", triad_parallel)):
        fn(a[:8], b[:8], c[:8], 3.0)
        best = math.inf
        for _ in range(repeats):
            start = time.perf_counter()
            fn(a, b, c, 3.0)
            best = min(best, time.perf_counter() - start)
        out[name] = round(TRIAD_BYTES_PER_ELEMENT * n / best / 1e9, 2)
    return out


# ---------------------------------------------------------------------------------------------- report


# ------------------------------------------------------------------------------------------------- run


def plan(options: BenchOptions, available: dict[str, tuple[bool, str]]) -> list[dict[str, Any]]:
    """The measurements, in order: per size and thread count, the solvers alternating A B A B; then the gate.

    Sizes up to ``full_time_max`` fluid particles run to ``t_end`` (``repeats`` times), larger ones the
    physical time of ``steps`` acoustic steps (``large_repeats`` times), PySPH there the time of
    ``pysph_steps`` steps only.

    The gate case runs once per repeat and thread count at ``gate_dx`` to ``gate_sph_t_end``, the
    reference solver and the adapter's PySPH alternating (``GATE_SOLVERS``).
    """

    case = load_case(CASES_DIR / f"{CASE}.yaml")
    specs = []
    for n_target in options.sizes:
        dx = dx_for_particles(n_target)
        n_fluid = 2.0 / dx**2
        small = n_fluid <= options.full_time_max * 1.05
        acoustic = (dx, case.numerics.h_over_dx, case.numerics.cfl, case.c0)
        t_end = options.t_end if small else steps_to_time(options.steps, *acoustic)
        t_peer = t_end if small else min(t_end, steps_to_time(options.pysph_steps, *acoustic))
        repeats = options.repeats if small else options.large_repeats
        solvers = [
            s
            for s in SOLVERS
            if available[s][0] and (s == "reference_sph" or n_fluid <= options.pysph_max * 1.05)
        ]
        for threads in options.threads:
            for repeat in range(repeats):
                for solver in solvers:
                    specs.append(
                        {"case": CASE, "solver": solver, "dx": dx, "threads": threads, "repeat": repeat,
                         "t_end": t_end if solver == "reference_sph" else t_peer}
                    )  # fmt: skip
    if options.gate_dx is not None:
        gate = [s for s in GATE_SOLVERS if available[s][0]]
        for threads in options.threads:
            for repeat in range(options.gate_repeats):
                for solver in gate:
                    specs.append(
                        {"case": GATE_CASE, "solver": solver, "dx": float(options.gate_dx),
                         "t_end": float(options.gate_sph_t_end), "threads": threads, "repeat": repeat}
                    )  # fmt: skip
    return specs


def run_bench(options: BenchOptions, log: Any = print) -> dict[str, Any]:
    """Measure, write ``bench.json`` and ``bench.png`` under ``options.out_dir`` and return the document."""
    available = {s: solver_available(s) for s in SOLVERS}
    for s, (ok, why) in available.items():
        log(f"{s}: {'available' if ok else f'unavailable ({why})'}")
    load_before = _load()
    bandwidth = stream_triad() if options.bandwidth else {}
    specs = plan(options, available)
    raw = []
    for k, spec in enumerate(specs, 1):
        log(
            f"[{k}/{len(specs)}] {spec.get('case', CASE)} {spec['solver']} dx={spec['dx']:g} "
            f"threads={spec['threads']} t_end={spec['t_end']:.4g}"
        )
        result = measure(spec, options.timeout_s)
        if "error" in result:
            log(f"    failed: {result['error']}")
        else:
            log(
                f"    {result['n_steps']} steps, stepping {result['step_s']:.3f} s, "
                f"JIT {result['compile_s']:.2f} s"
            )
        raw.append(result)
    pairs = {key: count_pairs(key[1], key[0])[0] for key in sorted({(case_of(s), s["dx"]) for s in specs})}
    summary = summarise(raw, pairs)
    ratios = ratio_rows(summary, raw, specs, available)
    external, external_runs = external_rows(
        summary, case_name=CASE, peers=options.external_peers, timeout_s=options.timeout_s, log=log
    )
    gate = gate_timing(options.gate_cells, options.gate_t_end) if options.gate_cells > 0 else []
    profile = run_profile(options, log)
    load_after = _load()
    notes = [f"{s}: unavailable ({why})" for s, (ok, why) in available.items() if not ok]
    notes += [
        f"machine load average (1, 5, 15 min) before {load_before}, after {load_after}",
        "OMP_WAIT_POLICY=passive for both solvers; threads: NUMBA_NUM_THREADS (reference), OMP_NUM_THREADS "
        "with PySPH's OpenMP build (PySPH, serial build for 1 thread)",
        "stepping time excludes JIT (numba; cached after the first run) and PySPH's code generation and "
        "Cython compilation (cached in ~/.pysph); 'JIT' / 'codegen' columns give the first compilation",
        "pair interactions: ordered fluid-neighbour pairs of the initial lattice times rate evaluations per "
        "step (reference 1, PySPH EPEC 2)",
        "memory: peak RSS minus the RSS after a tiny warm-up run in the same process, per particle",
        f"sizes up to {options.full_time_max} fluid particles run to t = {options.t_end:g} s "
        f"({options.repeats} repeats); larger ones the physical time of a fixed {options.steps} acoustic "
        f"steps (t = steps cfl h / c0; {options.large_repeats} repeat(s)), PySPH there the time of "
        f"{options.pysph_steps} acoustic steps, its stepping time scaled to the reference's physical time; "
        f"PySPH up to {options.pysph_max} fluid particles",
        f"gate case ({GATE_CASE}): both solvers on the same particles (fluid, walls, the moving gate) at "
        f"dx = {options.gate_dx} m to t = {options.gate_sph_t_end:g} s, {options.gate_repeats} run(s) per "
        "thread count; PySPH in the adapter's configuration only (the stock one has no moving body)",
        "PySPH configurations: 'adapter' (validation.solvers.pysph_adapter: Adami walls, EPEC, the case's "
        "kernel and alpha) and 'stock' (validation.solvers.pysph_stock: PySPH's dam_break_2d example, "
        "WCSPHScheme with dynamic walls, WendlandQuintic, PEC, alpha = 0.1) on the same particles; the ratio "
        "is PySPH's stepping time over the reference's, given only when both reached the end time",
        "external peers (validation.studies.bench_external: "
        f"{', '.join(options.external_peers) or 'none'}): their declared command from the suite's particles, "
        "on the threads their declaration gives; their stepping time is what they report (frame output "
        "included, compilation apart)",
    ]
    notes += [
        f"failed: {case_of(r)} {r['solver']} dx={r['dx']:g} threads={r['threads']}: {r['error']}"
        for r in raw
        if "error" in r
    ]
    notes += _profile_notes(options, profile)
    doc = {
        "created": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "machine": _machine(load_before, load_after, bandwidth),
        "ratios": ratios + external,
        "targets": target_rows(summary, ratios, profile if profile and "error" not in profile else None),
        "roofline": roofline(summary, bandwidth),
        **_profile_keys(profile),
        "tables": build_tables(summary, gate, ratios + external) + _profile_tables(profile),
        "figures": ["bench.png"],
        "notes": notes,
        "raw": {
            "runs": raw,
            "summary": summary,
            "gate": gate,
            "pairs": {f"{case} dx={dx:g}": v for (case, dx), v in pairs.items()},
            "external": external_runs,
            "options": {k: str(v) for k, v in asdict(options).items()},
        },
    }
    if summary:
        plot(summary, options.out_dir / "bench.png")
    else:
        doc["figures"] = []
    write_json(doc, options.out_dir / "bench.json", default=str)
    return doc


def _machine(load_before: list[float], load_after: list[float], bandwidth: dict[str, float]) -> dict:
    """The machine and the code the bench measured: the commit (``provenance.git_commit``, ``-dirty`` for
    uncommitted changes) and the digest of the run code (``validation.runs.store.code_digest``, what a run's
    key holds), so that a figure can be matched to the code it timed."""
    return {
        **provenance.machine(),
        "git_commit": provenance.git_commit(),
        "run_code_digest": code_digest(),
        "load_before": load_before,
        "load_after": load_after,
        "memory_bandwidth": bandwidth,
        "packages": provenance.package_versions(),
        "python_executable": platform.python_implementation(),
    }


def run_profile(options: BenchOptions, log: Any = print) -> dict[str, Any] | None:
    """The stage profile of ``validation.studies.bench_profile`` at ``options.profile_size`` (None when off):
    rows and
    summary, or {"error": ...}."""
    if options.profile_size is None:
        return None

    dx = dx_for_particles(options.profile_size)
    log(f"profile: dam_break dx={dx:g}, stages on 1 and 2 threads, {options.profile_calls} calls each")
    profile = measure_profile(dx, options.timeout_s, calls=options.profile_calls)
    if "error" in profile:
        log(f"    failed: {profile['error']}")
    else:
        s = profile["summary"]
        log(
            f"    step {s['step_threads_1_ms']:.3g} / {s['step_threads_2_ms']:.3g} ms on 1 / 2 threads: "
            f"efficiency {s['measured_efficiency']:.2f} (stages imply {s['amdahl_efficiency']:.2f}), "
            f"limited by {s['limiting_stage']}"
        )
    return profile


def _profile_keys(profile: dict[str, Any] | None) -> dict[str, Any]:
    """``profile`` and ``profile_summary`` of ``bench.json`` (absent without a profile; ``profile_summary``
    holds the error when it failed)."""
    if profile is None:
        return {}
    if "error" in profile:
        return {"profile": [], "profile_summary": {"error": profile["error"]}}
    return {
        "profile": profile["rows"],
        "profile_summary": profile["summary"],
        "profile_terms": profile["terms"],
    }


def _profile_tables(profile: dict[str, Any] | None) -> list[dict[str, Any]]:

    if profile is None or "error" in profile:
        return []
    return [profile_table(profile), terms_table(profile)]


def _profile_notes(options: BenchOptions, profile: dict[str, Any] | None) -> list[str]:
    if profile is None:
        return []
    if "error" in profile:
        return [f"failed: profile at {options.profile_size} fluid particles: {profile['error']}"]
    s = profile["summary"]
    return [
        f"profile (validation.studies.bench_profile): each stage of a dam-break step alone at "
        f"{s['particles']} "
        f"particles after {s['steps_before']} steps, median of {s['calls']} calls per thread count, 1 and 2 "
        f"threads alternating in one process; whole step: {s['step_batch']} steps through the step loop, "
        f"median of {s['step_repeats']}; 2-thread efficiency measured {s['measured_efficiency']:.3f}, "
        f"implied by the stage speed-ups {s['amdahl_efficiency']:.3f}, limited by {s['limiting_stage']} "
        f"(with it halved perfectly {s['efficiency_if_limit_halved']:.3f}); load average {s['load_average']}",
        f"machine speed at the profile (validation.studies.bench_profile.speed_probe, before and after): "
        f"{s['speed_probe_ns'][0]:g} and {s['speed_probe_ns'][1]:g} ns per probe iteration; the one-thread "
        f"step, {s['step_ns_per_particle_1_thread']:g} ns per particle, is {s['step_in_probe_units']:g} "
        f"probe iterations: compare profiles taken at other times in these units",
    ] + _core_notes(s)


def _core_notes(s: dict[str, Any]) -> list[str]:
    """The rate loop beside the speed probe, and the two-thread efficiency beside the host's second core."""
    if "second_core" not in s:
        return []
    return [
        f"rate loop on one thread: {s['rate_loop_ns_per_particle_1_thread']:g} ns per particle "
        f"({s['rate_loop_in_probe_units']:g} probe iterations)",
        f"second core (validation.studies.bench_profile.second_core_probe: two independent copies of the "
        f"probe loop at once, t_alone / t_together, the lower of before and after): {s['second_core']:g}; "
        f"the measured 2-thread efficiency {s['measured_efficiency']:.3f} is "
        f"{s['efficiency_over_second_core']:.3f} of what the host allowed"
        + (": the host starved the second core, so the efficiency is the host's, not the solver's"
           if s["second_core"] < 0.9 else ""),
    ]  # fmt: skip


def run_profile_only(options: BenchOptions, log: Any = print) -> dict[str, Any]:
    """``sphval bench --profile-only``: the stage profile alone, written as ``bench.json`` (with ``created``,
    ``machine``, ``profile``, ``profile_summary``, ``tables``, ``figures``, ``notes``) and returned."""
    if options.profile_size is None:
        options.profile_size = BenchOptions().profile_size
    load_before = _load()
    profile = run_profile(options, log)
    doc = {
        "created": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "machine": _machine(load_before, _load(), {}),
        **_profile_keys(profile),
        "tables": _profile_tables(profile),
        "figures": [],
        "notes": ["profile only (sphval bench --profile-only): no solver runs"]
        + _profile_notes(options, profile),
    }
    write_json(doc, options.out_dir / "bench.json", default=str)
    return doc


def _main(argv: Sequence[str]) -> int:
    if len(argv) == 2 and argv[0] == "--worker":
        print(json.dumps(worker(json.loads(argv[1]))), flush=True)
        return 0
    print(
        "usage: python -m validation.studies.bench --worker JSON (use `sphval bench` to benchmark)",
        file=sys.stderr,
    )
    return 2


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
