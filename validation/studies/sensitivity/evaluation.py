"""The evaluation of faulted runs: every check of the unchanged case, by
:mod:`validation.evaluation.evaluate`.

Two kinds of cell: a check's metric on the run at the matrix's dx, and, for a check that asserts an order
of convergence, its *order cell*: the observed order of its metric over the case's default ladder with the
fault planted at every rung, judged by the case's two-sided band
(:func:`validation.evaluation.evaluate.convergence_row`, the row ``make validate`` reports). A rung that
stopped early or left no results fails the order cell.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from reference_solver.faults import FAULTS
from validation.checks.base import FAIL, NOT_APPLICABLE, PASS, CheckResult
from validation.evaluation.ensemble import ensemble_summary
from validation.evaluation.evaluate import convergence_rows, early_stop, evaluate_case, study_provenance
from validation.evaluation.study import Study
from validation.runs.store import RunRecord
from validation.schema.ensemble import ENSEMBLE_PREFIX
from validation.studies.sensitivity.expectations import written_before
from validation.studies.sensitivity.matrix import CAUGHT_VERDICTS, Cell, FaultRun, Matrix
from validation.studies.sensitivity.plan import asserted_orders
from validation.studies.sensitivity.terms import CONTROL, FAULTED_SOLVER


def cells_for_run(
    case: Any, fault: str, results: Sequence[CheckResult], run: RunRecord, control: Mapping[str, str]
) -> list[Cell]:
    """The matrix cells of one run from its check results (``control``: check -> the control's verdict).

    A run that stopped early fails every check it still passed or left n/a, with the stop reason; a check
    that is n/a on the faulted run where it applied on the control counts as caught.
    """
    cells = []
    for res in results:
        verdict, detail = res.verdict, res.detail
        if run.status == "stopped" and verdict in (PASS, NOT_APPLICABLE):
            verdict = FAIL
            detail = f"run stopped early ({run.reason}); partial results never pass" + (
                f"; {detail}" if detail else ""
            )
        caught = verdict in CAUGHT_VERDICTS
        if (
            fault != CONTROL
            and verdict == NOT_APPLICABLE
            and control.get(res.check, NOT_APPLICABLE) != NOT_APPLICABLE
        ):
            caught = True
            detail = f"n/a here but {control[res.check]} on the control" + (f"; {detail}" if detail else "")
        cells.append(
            Cell(
                case=case.name,
                fault=fault,
                check=res.check,
                solver=res.solver,
                value=float(res.value),
                tolerance=float(res.tolerance),
                verdict=verdict,
                caught=caught,
                metric=res.metric,
                detail=detail,
            )
        )
    return cells


def order_cells(
    case: Any, fault: str, runs: Sequence[RunRecord], study: Any, known: Sequence[CheckResult] = ()
) -> list[Cell]:
    """The order cells of ``fault`` on ``case`` from its runs at every rung (``runs``: the fault's own, at
    each dx of the ladder, and the peers'). ``known``: the fault's check results already evaluated (at the
    matrix's dx); only the other rungs are evaluated here.

    Each is the convergence row that ``make validate`` computes for the check (observed order, asserted
    order and band, verdict), on the faulted runs. A rung run that stopped early or failed fails the cell
    with its reason: a defect that stops a finer run is caught, never excused.
    """

    names = asserted_orders(case)
    if not names:
        return []
    mine = sorted((r for r in runs if r.solver == FAULTED_SOLVER), key=lambda r: -r.dx)
    stops = []
    for rec in mine:
        ds = study.results(case.name, FAULTED_SOLVER, rec.dx) if rec.has_results else None
        why = (early_stop(case, ds, rec) if ds is not None else (rec.reason or rec.status)) or ""
        if why:
            stops.append(f"dx = {rec.dx:g}: {why}")
    done = {r.dx for r in known if r.solver == FAULTED_SOLVER}
    rest = [r for r in runs if not (r.solver == FAULTED_SOLVER and any(math.isclose(r.dx, d) for d in done))]
    results = [*known, *(r for r in evaluate_case(case, rest, study) if r.solver == FAULTED_SOLVER)]
    cells = []
    for row in convergence_rows(case, results):
        if row.check not in names or row.solver != FAULTED_SOLVER or row.expected_order is None:
            continue
        verdict, detail = (
            row.verdict,
            (
                f"order {row.observed_order:.3g} against {row.expected_order:g} +- {row.order_tolerance:g} "
                f"over dx = {', '.join(f'{d:g}' for d in row.dx)} "
                f"(metric {', '.join(f'{v:.3g}' for v in row.values)})"
            ),
        )
        if stops:
            verdict = FAIL
            detail = f"a rung stopped early ({'; '.join(stops)}); partial results never pass; {detail}"
        if verdict not in (PASS, FAIL):
            verdict = FAIL
        name = f"{row.check} (order)"
        caught = fault != CONTROL and verdict in CAUGHT_VERDICTS
        cells.append(
            Cell(
                case=case.name,
                fault=fault,
                check=name,
                solver=FAULTED_SOLVER,
                value=float(row.observed_order),
                tolerance=float(row.order_tolerance),
                verdict=verdict,
                caught=caught,
                metric="observed_order",
                detail=detail,
                expected=float(row.expected_order),
            )
        )
    return cells


def evaluate_matrix(
    cases: Mapping[str, Any],
    case_paths: Mapping[str, Path],
    records: Sequence[RunRecord],
    *,
    expectations: Mapping[str, Mapping[str, str]],
    t_end: Mapping[str, float] | None = None,
    default_numerics: Mapping[str, bool] | None = None,
    matrix_dx: Mapping[str, float] | None = None,
    not_applicable: Mapping[str, Mapping[str, str]] | None = None,
    expectation_commits: Mapping[str, Mapping[str, set[str]]] | None = None,
) -> Matrix:
    """The matrix of ``records``: every check of each unchanged case on each of its faulted runs.

    Each faulted run of :data:`FAULTED_SOLVER` is evaluated in a study of its own with the case's
    unfaulted peer runs (the shallow-water model some checks compare with), by
    :func:`validation.evaluation.evaluate.evaluate_case`.
    ``t_end`` (per case, default the case's) and ``default_numerics`` (per case, default True) say what the
    runs were asked for; ``matrix_dx`` (per case, default the case's ``numerics.dx``) the spacing of the
    matrix's rows: runs at other spacings are rung runs, evaluated into order cells (:func:`order_cells`).
    ``not_applicable`` (per case, fault -> reason): the faults that cannot act on each case, not run
    (:func:`~validation.studies.sensitivity.applicability.inapplicable_faults`).
    ``expectation_commits`` (per case and fault, the commits of the entry's lines,
    :func:`~validation.studies.sensitivity.expectations.entry_commits`): an expectation judges a row only
    when it was in the code that made the row's run (:func:`~.expectations.written_before`); a late one is
    recorded in ``Matrix.late_expectations`` and excuses nothing. None: every entry is late.
    """

    default_numerics = dict(default_numerics or {})
    t_end = dict(t_end or {})
    cells: list[Cell] = []
    runs: list[FaultRun] = []
    matrix_dx = dict(matrix_dx or {})
    late: dict[str, dict[str, str]] = {}
    for name, case in cases.items():
        dx0 = float(matrix_dx.get(name, case.numerics.dx))
        mine = [r for r in records if r.case == name and not r.variant.startswith(ENSEMBLE_PREFIX)]
        members = [r for r in records if r.case == name and r.variant.startswith(ENSEMBLE_PREFIX)]
        spreads: dict[str, tuple[float, float]] = {}
        at_dx0 = [r for r in mine if math.isclose(r.dx, dx0)]
        peers = [r for r in at_dx0 if r.solver != FAULTED_SOLVER]
        faulted = sorted((r for r in at_dx0 if r.solver == FAULTED_SOLVER), key=lambda r: r.fault != CONTROL)
        rung_runs = [r for r in mine if r.solver == FAULTED_SOLVER and not math.isclose(r.dx, dx0)]
        all_peers = [r for r in mine if r.solver != FAULTED_SOLVER]
        control: dict[str, str] = {}
        for rec in faulted:
            study = _study(case, case_paths[name], [rec, *peers])
            if rec.fault in expectations.get(name, {}):
                why = _late(expectation_commits, name, rec, study)
                if why:
                    late.setdefault(name, {})[rec.fault] = why
            results = [r for r in evaluate_case(case, study.runs, study) if r.solver == FAULTED_SOLVER]
            row = cells_for_run(case, rec.fault, results, rec, control)
            ladder = [rec, *(r for r in rung_runs if r.fault == rec.fault)]
            if len(ladder) > 1:
                ladder_study = _study(case, case_paths[name], [*ladder, *all_peers])
                row += order_cells(case, rec.fault, ladder_study.runs, ladder_study, results)
            if rec.fault == CONTROL:
                control = {c.check: c.verdict for c in row}
                if members and case.ensemble is not None:
                    spreads = _control_spreads(case, case_paths[name], row, members, peers)
                    runs += [_fault_run(case, r, t_end, default_numerics) for r in members]
            else:
                row = [_not_where_the_control_fails(c, control) for c in row]
                if spreads:
                    row = [_beyond_spread(c, spreads) for c in row]
            cells += row
            runs += [_fault_run(case, r, t_end, default_numerics, rung=True) for r in ladder[1:]]
            runs.append(_fault_run(case, rec, t_end, default_numerics))
    return Matrix(
        cells=cells,
        runs=runs,
        expectations={k: dict(v) for k, v in expectations.items() if k in cases},
        faults={f.name: f.description for f in FAULTS.values()},
        provenance={**study_provenance(), "date": datetime.now(UTC).isoformat(timespec="seconds")},
        not_applicable={k: dict(v) for k, v in (not_applicable or {}).items() if k in cases},
        late_expectations=late,
    )


def _late(commits: Mapping[str, Mapping[str, set[str]]] | None, case: str, rec: RunRecord, study: Any) -> str:
    """Why the expectation of (``case``, ``rec.fault``) is late for the run ``rec``, or ``""``."""
    entry = (commits or {}).get(case, {}).get(rec.fault)
    if entry is None:
        return "the entry's commit is unknown"
    ds = study.results(case, FAULTED_SOLVER, rec.dx) if rec.has_results else None
    if ds is None:
        return "the run left no results to date it"
    return written_before(entry, str(ds.attrs.get("git_commit", "")))


def _control_spreads(
    case: Any, path: Path, control: list[Cell], members: list[RunRecord], peers: list[RunRecord]
) -> dict[str, tuple[float, float]]:
    """(mean, spread) of each ensemble check's metric over the control and its perturbed members
    (:func:`validation.evaluation.ensemble.ensemble_summary`); the control's cells note them."""
    values: dict[str, list[float]] = {c.check: [c.value] for c in control if c.check in case.ensemble.checks}
    for rec in members:
        study = _study(case, path, [rec, *peers])
        got = {r.check: r.value for r in evaluate_case(case, study.runs, study) if r.solver == FAULTED_SOLVER}
        for check, vals in values.items():
            vals.append(got.get(check, math.nan) if rec.has_results else math.nan)
    out = {check: ensemble_summary(vals) for check, vals in values.items()}
    for c in control:
        if c.check in out:
            mean, spread = out[c.check]
            note = f"control ensemble of {len(values[c.check])}: mean {mean:.3g}, spread {spread:.3g}"
            c.detail = f"{c.detail}; {note}" if c.detail else note
    return out


def _not_where_the_control_fails(cell: Cell, control: Mapping[str, str]) -> Cell:
    """``cell`` not caught when the correct solver fails (or errs on) the same check: a check the control
    fails tells a defect from nothing, so its failure on a faulted run is no evidence of a catch."""
    if not cell.caught or control.get(cell.check) not in CAUGHT_VERDICTS:
        return cell
    why = f"the control {control[cell.check]}s this check too: no catch"
    return replace(cell, caught=False, detail=f"{cell.detail}; {why}" if cell.detail else why)


def _beyond_spread(cell: Cell, spreads: dict[str, tuple[float, float]]) -> Cell:
    """``cell`` caught only when its metric moved from the control ensemble's mean by more than its spread
    (a catch inside the spread is round-off's, not the defect's); a check without an ensemble is kept."""
    if cell.check not in spreads or not cell.caught or cell.verdict != FAIL:
        return cell
    mean, spread = spreads[cell.check]
    moved = abs(cell.value - mean)
    if math.isfinite(spread) and math.isfinite(cell.value) and moved > spread:
        return cell
    why = f"moved {moved:.3g} from the control ensemble's mean, not beyond its spread {spread:.3g}"
    return replace(cell, caught=False, detail=f"{cell.detail}; {why}" if cell.detail else why)


def _study(case: Any, path: Path, runs: list[RunRecord]) -> Any:
    """A one-case study of ``runs`` for the evaluation layer (no checks evaluated yet)."""

    return Study(
        cases={case.name: case},
        case_paths={case.name: path},
        runs=runs,
        checks=[],
        convergence=[],
        provenance={},
    )


def _fault_run(
    case: Any,
    rec: RunRecord,
    t_end: Mapping[str, float],
    default_numerics: Mapping[str, bool],
    *,
    rung: bool = False,
) -> FaultRun:
    """The matrix's record of run ``rec`` of ``case`` (a rung run behind the order cells with ``rung``)."""
    return FaultRun(
        case=case.name,
        fault=rec.fault,
        solver=rec.solver,
        dx=rec.dx,
        t_end=float(t_end.get(case.name, case.t_end)),
        default_numerics=default_numerics.get(case.name, True),
        status=rec.status,
        reason=rec.reason,
        wall_time_s=rec.wall_time_s,
        reused=rec.reused,
        folder=rec.folder,
        rung=rung,
        variant=rec.variant,
        code=run_code(rec),
    )


def run_code(rec: RunRecord) -> str:
    """The code that made ``rec``: its solver version and run-code digest from the run's key ("" if none)."""
    if not rec.key:
        return ""
    return f"{rec.key.get('solver_version', '?')} code {str(rec.key.get('code', '?'))[:12]}"
