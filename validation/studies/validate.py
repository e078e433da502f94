"""``sphval validate``: run every case's ladder with every applicable solver, check, converge, report.

The flow is one way: case files -> runs (reused when their inputs are unchanged) -> check results ->
convergence rows -> :class:`~validation.evaluation.study.Study` -> report. Runs brought with ``sphval import``
(:mod:`validation.runs.imports`) are found in the run store and judged with the rest; a solver asked for with
``solvers`` that has no run of a case is recorded as such (:attr:`Study.missing_runs`), a failure. The
report is written atomically, so an interrupted validation leaves the previous report intact.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from validation.checks.base import NOT_APPLICABLE, CheckResult
from validation.evaluation.evaluate import (  # noqa: F401 - re-exported for callers of the first version
    KERNELS_FILE,
    PRIMARY_SOLVER,
    build_study,
    case_solvers,
    convergence_rows,
    dx_ladder,
    evaluate_case,
    solver_ladder,
    verify_kernels,
)
from validation.evaluation.parameter_ladders import LADDER_SOLVER, parameter_rows
from validation.evaluation.study import ParameterRow, Study
from validation.runs.imports import imported_runs
from validation.runs.store import RunRecord, read_record, run_case, run_dir
from validation.solvers import ADAPTERS
from validation.solvers.base import Progress
from validation.studies.plan import (
    CaseFile,
    PlannedRun,
    case_files,
    ladder_runs,
    member_runs,
    parameter_ladder_runs,
)

#: ``progress_factory(label)`` returns the progress callback of one run (``t, t_end, n_steps``).
ProgressFactory = Callable[[str], Progress]

# The evaluation layer's names, kept importable from here for callers of the first version.
ladder = dx_ladder


class NothingToValidate(ValueError):
    """The selection of cases and solvers gives no run or no check result; nothing is written."""


#: The judged solvers by default: the reference solver is the one under test.
DEFAULT_JUDGED: tuple[str, ...] = (PRIMARY_SOLVER,)


def judged_solvers(judged: Sequence[str] | None, solvers: Sequence[str] | None) -> tuple[str, ...] | None:
    """The solvers under test: ``judged`` (None: all), except that the default (the reference solver) gives
    way to the selected ``solvers`` when the selection leaves the reference solver out, so that
    ``--solver swe_fipy`` judges the solver it runs.

    >>> judged_solvers(DEFAULT_JUDGED, ["swe_fipy"]), judged_solvers(DEFAULT_JUDGED, None)
    (('swe_fipy',), ('reference_sph',))
    """
    if judged is None:
        return None
    if solvers and tuple(judged) == DEFAULT_JUDGED and not set(judged) & set(solvers):
        return tuple(solvers)
    return tuple(judged)


def plan_runs(
    cases: Sequence[CaseFile], ladder: str = "default", solvers: Sequence[str] | None = None
) -> list[PlannedRun]:
    """The runs of a validation (the planner's, :func:`validation.studies.plan.ladder_runs`);
    :class:`NothingToValidate` when there is none."""
    plan = ladder_runs(cases, ladder, solvers)
    if not plan and not any(s not in ADAPTERS for s in solvers or ()):  # an imported solver has no plan
        which = f"solvers {', '.join(solvers)}" if solvers else "solvers"
        names = ", ".join(c.name for c in cases) or "the selection"
        raise NothingToValidate(
            f"no case of {names} has a check for the {which} on the "
            f"{ladder!r} ladder: nothing to run, the report is left as it was"
        )
    return plan


def validate(
    case_paths: Sequence[str | Path | CaseFile],
    *,
    out: Path = Path("reports"),
    force: bool = False,
    ladder: str = "default",
    solvers: Sequence[str] | None = None,
    judged: Sequence[str] | None = DEFAULT_JUDGED,
    animations: bool = True,
    run: bool = True,
    write: bool = True,
    progress: ProgressFactory | None = None,
    plan: Sequence[PlannedRun] | None = None,
) -> Study:
    """Run (or, with ``run=False``, only collect) every case's ladder and write the report to ``out``.

    ``case_paths`` are case files, loaded here, or cases the caller loaded (:class:`CaseFile`); ``plan``
    the runs the caller planned for them with :func:`plan_runs` (planned here when not given).
    ``progress(label)``, when given, returns the progress callback of each run (the CLI's progress bar).
    ``judged`` names the solvers under test (None: every solver), whose failures fail the study
    (:attr:`Study.all_passed`); another solver's failures are findings. A selection with no run, or with
    runs but no check result, raises :class:`NothingToValidate` and writes nothing: the previous report and
    its ``metrics.csv`` (which the "newly n/a" guard compares against) stay as they were.
    """
    start = time.perf_counter()
    out = Path(out)
    root = out / "runs"
    files = {f.name: f for f in case_files(case_paths)}
    cases = {name: f.case for name, f in files.items()}
    paths = {name: f.path for name, f in files.items()}
    plan = list(plan) if plan is not None else plan_runs(list(files.values()), ladder, solvers)
    judged = judged_solvers(judged, solvers)
    runs: list[RunRecord] = []
    for k, planned in enumerate(plan, start=1):
        name, solver, dx = planned.case_name, planned.solver, planned.dx
        if run:
            label = f"[{k}/{len(plan)}] {name} {solver} dx={dx:g}"
            rec = run_planned(planned, root, label, force=force, progress=progress)
        else:
            rec = read_record(planned.folder(root)) or _not_run(name, solver, dx, root)
        runs.append(rec)
    missing = []
    for name, source in files.items():
        found = imported_runs(root, name, source.sha256)
        brought = [r for r in found if not solvers or r.solver in solvers]
        runs += brought
        for solver in solvers or ():
            if solver not in ADAPTERS and not any(r.solver == solver for r in brought):
                missing.append((name, solver))
    members = ensemble_members(
        list(files.values()), ladder, solvers, root, run=run, force=force, progress=progress
    )
    study = build_study(cases, paths, runs, ladder=ladder, ensemble_runs=members)
    if run:
        study.parameters = _parameter_ladders(list(files.values()), runs, root, force, solvers)
    if not study.checks:
        asked = "".join(f"; {solver} has no run of {name}" for name, solver in missing)
        raise NothingToValidate(
            f"{len(runs)} runs gave no check result{asked}: the report in {out} is left as it was"
        )
    study.judged = judged
    study.missing_runs = missing
    study.kernel_file = verify_kernels(out / KERNELS_FILE)
    study.newly_not_applicable_results = newly_not_applicable_results(study, out / "metrics.csv")
    study.newly_not_applicable = [
        f"{c.case}/{c.check} [{c.solver}]: {c.detail}" for c in study.newly_not_applicable_results
    ]
    study.wall_time_s = time.perf_counter() - start
    if write:
        from validation.report import write_report

        write_report(study, out, animations=animations)
    _print_summary(study)
    return study


def run_planned(
    planned: PlannedRun,
    root: Path,
    label: str,
    *,
    force: bool = False,
    progress: ProgressFactory | None = None,
) -> RunRecord:
    """Run (or reuse) one planned run under ``root`` (:func:`validation.runs.store.run_case` with the plan's
    spacing, end time, variant and overrides) and print one line: ``label``, its state, reason and time."""
    rec = run_case(
        planned.case_path,
        planned.solver,
        dx=planned.dx,
        t_end=planned.t_end,
        variant=planned.variant,
        overrides=dict(planned.overrides),
        root=root,
        force=force,
        progress=progress(label) if progress is not None else None,
        case=planned.case,
    )
    state = "reused" if rec.reused else rec.status
    print(f"{label}: {state} ({rec.reason}) {rec.wall_time_s:.1f} s", file=sys.stderr)
    return rec


def ensemble_members(
    cases: Sequence[CaseFile],
    ladder: str,
    solvers: Sequence[str] | None,
    root: Path,
    *,
    run: bool = True,
    force: bool = False,
    progress: ProgressFactory | None = None,
) -> list[RunRecord]:
    """The perturbed members of every case that declares an ensemble, as the planner gives them
    (:func:`validation.studies.plan.member_runs`), run or reused."""
    out: list[RunRecord] = []
    planned = member_runs(cases, ladder, solvers)
    for k, member in enumerate(planned, start=1):
        name, dx, variant = member.case_name, member.dx, member.variant
        if run:
            label = f"[ensemble {k}/{len(planned)}] {name} {member.solver} dx={dx:g}"
            rec = run_planned(member, root, label, force=force, progress=progress)
        else:
            folder = member.folder(root)
            rec = read_record(folder) or RunRecord(
                name, member.solver, dx, variant, str(folder), "failed", "not run"
            )
        out.append(rec)
    return out


def _parameter_ladders(
    files: Sequence[CaseFile], runs: list[RunRecord], root: Path, force: bool, solvers: Sequence[str] | None
) -> list[ParameterRow]:
    """Run each case's time-step and sound-speed ladders at fixed dx, as the planner gives them
    (:func:`validation.studies.plan.parameter_ladder_runs`), and measure its ordered checks there."""
    planned = parameter_ladder_runs(files, "default", solvers)
    rows: list[ParameterRow] = []
    for source in files:
        mine = [p for p in planned if p.case_name == source.name]
        if not mine:
            continue
        own = next(
            (
                r
                for r in runs
                if r.case == source.name
                and r.solver == LADDER_SOLVER
                and r.variant == "default"
                and math.isclose(r.dx, mine[0].dx, rel_tol=1e-9)
            ),
            None,
        )
        done = {}
        for p in mine:
            done[p.variant] = run_planned(
                p, root, f"{p.case_name} {p.solver} dx={p.dx:g} {p.variant}", force=force
            )
        rows += parameter_rows(source.case, own, done)
    return rows


def newly_not_applicable(study: Study, previous_metrics: Path) -> list[str]:
    """Checks at the finest dx that had a verdict in the previous report's ``metrics.csv`` and are n/a now.

    A check that stops applying (a solver that no longer records an observable, a run that no longer
    reaches a reference's validity window) must not turn a failure into silence.
    """
    return [
        f"{c.case}/{c.check} [{c.solver}]: {c.detail}"
        for c in newly_not_applicable_results(study, previous_metrics)
    ]


def newly_not_applicable_results(study: Study, previous_metrics: Path) -> list[CheckResult]:
    """The n/a results of :func:`newly_not_applicable`."""
    if not previous_metrics.exists():
        return []
    import pandas as pd

    try:
        before = pd.read_csv(previous_metrics, keep_default_na=False)
    except (OSError, ValueError):
        return []
    applied = set()
    for (case, check, solver), rows in before.groupby(["case", "check", "solver"]):
        finest = rows.loc[rows["dx"].astype(float).idxmin()]
        if finest["verdict"] != NOT_APPLICABLE:
            applied.add((case, check, solver))
    return [c for c in study.not_applicable if (c.case, c.check, c.solver) in applied]


def _not_run(case: str, solver: str, dx: float, root: Path) -> RunRecord:
    """The record of a run that has no folder: its solver is unavailable here, or it was not run."""
    folder = str(run_dir(root, case, solver, dx))
    ok, why = ADAPTERS[solver].available()
    if not ok:
        return RunRecord(case, solver, dx, "default", folder, "unavailable", why)
    return RunRecord(case, solver, dx, "default", folder, "failed", "not run")


def judged_line(study: Study) -> str:
    """Which solvers the exit status judges, in words."""
    if study.judged is None:
        return "judged: every solver that ran"
    return f"judged: {', '.join(study.judged)} (other solvers' failures are findings, not a failed build)"


def _print_summary(study: Study) -> None:
    finest = study.finest_checks()
    n_pass = sum(c.verdict == "pass" for c in finest)
    n_na = sum(c.verdict == NOT_APPLICABLE for c in finest)
    print(
        f"{n_pass} of {len(finest)} checks pass at the finest resolution ({n_na} not applicable); "
        f"{len(study.failed_orders)} convergence orders below expectation; "
        f"{len(study.findings)} findings of solvers not judged; {study.wall_time_s:.0f} s; "
        f"{judged_line(study)}",
        file=sys.stderr,
    )
    for c in study.failures:
        value = "nan" if math.isnan(c.value) else f"{c.value:.4g}"
        tag = c.verdict.upper() if study.is_judged(c.solver) else f"FINDING ({c.verdict}, not judged)"
        print(
            f"  {tag}: {c.case}/{c.check} [{c.solver}, dx={c.dx:g}] "
            f"{c.metric} = {value} (tolerance {c.tolerance:g}) {c.detail}",
            file=sys.stderr,
        )
    for c in study.not_applicable:
        print(f"  n/a: {c.case}/{c.check} [{c.solver}, dx={c.dx:g}] {c.detail}", file=sys.stderr)
    for case, solver in study.missing_runs:
        print(
            f"  NO RUN: {case} [{solver}]: no run of this solver for the case (sphval import)",
            file=sys.stderr,
        )
    for c in study.unjudged:
        print(
            f"  NOT JUDGED: {c.case}/{c.check} [{c.solver}] did not run on the imported run", file=sys.stderr
        )
    for line in study.newly_not_applicable:
        print(f"  NOW N/A (applied on the previous report): {line}", file=sys.stderr)
    for row in study.failed_orders:
        tag = "ORDER" if study.is_judged(row.solver) else "FINDING (order, not judged)"
        print(
            f"  {tag}: {row.case}/{row.check} [{row.solver}] observed {row.observed_order:.2f}, "
            f"expected {row.expected_order} +- {row.order_tolerance}",
            file=sys.stderr,
        )
