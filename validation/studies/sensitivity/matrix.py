"""The matrix model: cells, runs, per-case summaries and the rules that decide caught, blind and narrow."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from typing import Any

from validation.checks.base import ERROR, FAIL
from validation.studies.sensitivity.terms import CONTROL, FAULTED_SOLVER

#: Verdicts of a check that count as catching a defect.
CAUGHT_VERDICTS = (FAIL, ERROR)

#: A failing metric below this multiple of its tolerance is a *narrow* catch: a reading aid, not a verdict.
#: Where the control itself sits near the tolerance, such a catch is at the level of the control's own
#: error, and the report says so rather than let it count silently as evidence.
NARROW_MARGIN = 1.1


@dataclass
class Cell:
    """One check of one case on one (faulted) run: its measured value and whether it caught the defect."""

    case: str
    fault: str
    check: str
    solver: str
    value: float
    tolerance: float
    verdict: str
    caught: bool
    metric: str = ""
    detail: str = ""
    expected: float = math.nan
    """The asserted order of an *order cell* (``value`` is then the observed order over the case's default
    ladder and ``tolerance`` the two-sided band); NaN for a cell of one run's metric."""

    @property
    def is_order(self) -> bool:
        """An order cell: a check's observed order over the ladder, each rung run with the fault."""
        return math.isfinite(self.expected)

    @property
    def narrow(self) -> bool:
        """A metric past its tolerance by less than :data:`NARROW_MARGIN` (not an error, a stop or an n/a).

        For an order cell: an observed order outside its band by less than that margin of the band.
        """
        if not (self.caught and self.verdict == FAIL and math.isfinite(self.value) and self.tolerance > 0):
            return False
        if self.is_order:
            return self.tolerance < abs(self.value - self.expected) < NARROW_MARGIN * self.tolerance
        return self.tolerance < self.value < NARROW_MARGIN * self.tolerance


@dataclass
class FaultRun:
    """The run behind one row of the matrix."""

    case: str
    fault: str
    solver: str
    dx: float
    t_end: float
    default_numerics: bool
    status: str
    reason: str = ""
    wall_time_s: float = 0.0
    reused: bool = False
    folder: str = ""
    rung: bool = False
    """A run at another rung of the default ladder, behind the order cells only."""
    commit: str = ""
    """The solver commit the row was measured at (the matrix's own when empty)."""
    variant: str = "default"
    """``ensemble_NN`` for a perturbed member of the control's ensemble (behind the spread of a case's
    ensemble checks), else ``default``."""
    code: str = ""
    """The code that made the run: the solver's version and the digest of the run code
    (:func:`validation.runs.store.run_key`); empty for a run that left no key (a crash before it ran)."""


@dataclass
class CaseSummary:
    """What one case's checks make of the defects."""

    case: str
    defects: list[str]
    caught: dict[str, list[str]]  # fault -> the checks that caught it
    expected_blind: dict[str, str]  # fault -> the reason from the expectations file
    unexpected_blind: list[str]
    stale_expectations: dict[str, list[str]]  # listed as blind, yet caught (fault -> checks)
    control_failures: list[Cell]
    narrow: list[str] = field(default_factory=list)  # caught, but only by narrow catches
    not_applicable: dict[str, str] = field(default_factory=dict)  # fault -> why it cannot act on the case
    mixed_code: list[str] = field(default_factory=list)  # the codes of the case's runs, when more than one
    late_expectations: dict[str, str] = field(default_factory=dict)  # fault -> why it was written too late

    @property
    def passed(self) -> bool:
        """The control passes, every defect is caught or expected blind, and control and defects were run
        by one code."""
        return not self.control_failures and not self.unexpected_blind and not self.mixed_code


@dataclass
class Matrix:
    """Every cell and run of a sensitivity study, the expectations it was judged against, and provenance."""

    cells: list[Cell]
    runs: list[FaultRun]
    expectations: dict[str, dict[str, str]] = field(default_factory=dict)
    faults: dict[str, str] = field(default_factory=dict)  # name -> description
    provenance: dict[str, Any] = field(default_factory=dict)
    not_applicable: dict[str, dict[str, str]] = field(default_factory=dict)
    """Per case, the faults that cannot act on it and why (not run; neither caught nor blind)."""
    late_expectations: dict[str, dict[str, str]] = field(default_factory=dict)
    """Per case, the expectations written after the run they would judge (or not committed), and why: they
    excuse no blind spot (:mod:`validation.studies.sensitivity.expectations`)."""

    @property
    def cases(self) -> list[str]:
        """Case names in the order they first appear."""
        return list(dict.fromkeys(r.case for r in self.runs if not r.rung and r.variant == "default"))

    def checks(self, case: str) -> list[str]:
        return list(dict.fromkeys(c.check for c in self.cells if c.case == case))

    def fault_names(self, case: str) -> list[str]:
        """The control first, then the defects in the order they were run."""
        names = list(
            dict.fromkeys(
                r.fault for r in self.runs if r.case == case and not r.rung and r.variant == "default"
            )
        )
        return sorted(names, key=lambda f: f != CONTROL)

    def run(self, case: str, fault: str) -> FaultRun | None:
        """The run of the row (case, fault) at the matrix's dx (not a rung run)."""
        return next(
            (
                r
                for r in self.runs
                if r.case == case and r.fault == fault and not r.rung and r.variant == "default"
            ),
            None,
        )

    def rungs(self, case: str, fault: str) -> list[FaultRun]:
        """The rung runs of (case, fault), behind its order cells."""
        return [
            r for r in self.runs if r.case == case and r.fault == fault and r.rung and r.variant == "default"
        ]

    def cell(self, case: str, fault: str, check: str) -> Cell | None:
        return next((c for c in self.cells if (c.case, c.fault, c.check) == (case, fault, check)), None)

    def largest_shift(self, case: str, fault: str) -> tuple[str, float] | None:
        """The check whose metric ``fault`` moved most from the control's, and the move in tolerances.

        Only checks with finite values on both runs and a positive tolerance count; None if there are none.
        """
        best: tuple[str, float] | None = None
        for c in self.cells:
            if c.case != case or c.fault != fault:
                continue
            ref = self.cell(case, CONTROL, c.check)
            if ref is None or not (math.isfinite(c.value) and math.isfinite(ref.value) and c.tolerance > 0):
                continue
            moved = (c.value - ref.value) / c.tolerance
            if best is None or abs(moved) > abs(best[1]):
                best = (c.check, moved)
        return best

    def codes(self, case: str) -> list[str]:
        """The codes (solver version and run-code digest) of the runs of ``case``, control, defects and
        rungs; one code when the rows are comparable."""
        return sorted({r.code for r in self.runs if r.case == case and r.code})

    def caught_by(self, case: str, fault: str) -> list[str]:
        """The checks of ``case`` that catch ``fault``."""
        return [c.check for c in self.cells if c.case == case and c.fault == fault and c.caught]

    def summary(self, case: str) -> CaseSummary:
        late = self.late_expectations.get(case, {})
        expected = {f: why for f, why in self.expectations.get(case, {}).items() if f not in late}
        defects = [f for f in self.fault_names(case) if f != CONTROL]
        caught = {f: self.caught_by(case, f) for f in defects}
        return CaseSummary(
            case=case,
            defects=defects,
            caught={f: v for f, v in caught.items() if v},
            expected_blind={f: expected[f] for f in defects if not caught[f] and f in expected},
            unexpected_blind=[f for f in defects if not caught[f] and f not in expected],
            stale_expectations={f: caught[f] for f in defects if caught[f] and f in expected},
            control_failures=[
                c
                for c in self.cells
                if c.case == case and c.fault == CONTROL and c.verdict in CAUGHT_VERDICTS
            ]
            + self._control_missing(case),
            narrow=[
                f
                for f in defects
                if caught[f]
                and all(c.narrow for c in self.cells if c.case == case and c.fault == f and c.caught)
            ],
            not_applicable=dict(self.not_applicable.get(case, {})),
            mixed_code=codes if len(codes := self.codes(case)) > 1 else [],
            late_expectations=dict(late),
        )

    def _control_missing(self, case: str) -> list[Cell]:
        if self.run(case, CONTROL) is not None:
            return []
        return [
            Cell(case, CONTROL, "<control>", FAULTED_SOLVER, math.nan, math.nan, ERROR, True, "", "not run")
        ]

    @property
    def passed(self) -> bool:
        """Every case's control passes and every defect is caught or expected blind."""
        return bool(self.runs) and all(self.summary(c).passed for c in self.cases)

    # ------------------------------------------------------------------------------ serialisation

    def to_dict(self) -> dict[str, Any]:
        return {
            "provenance": self.provenance,
            "faults": self.faults,
            "expectations": self.expectations,
            "not_applicable": self.not_applicable,
            "late_expectations": self.late_expectations,
            "runs": [asdict(r) for r in self.runs],
            "cells": [_json_cell(c) for c in self.cells],
            "summary": {
                case: {
                    "defects": len(s.defects),
                    "caught": s.caught,
                    "expected_blind": s.expected_blind,
                    "unexpected_blind": s.unexpected_blind,
                    "stale_expectations": s.stale_expectations,
                    "control_failures": [c.check for c in s.control_failures],
                    "narrow": s.narrow,
                    "not_applicable": s.not_applicable,
                    "mixed_code": s.mixed_code,
                    "late_expectations": s.late_expectations,
                }
                for case, s in ((case, self.summary(case)) for case in self.cases)
            },
            "passed": self.passed,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Matrix:
        cells = [
            Cell(
                **{
                    **c,
                    "value": float(c["value"]),
                    "tolerance": float(c["tolerance"]),
                    "expected": float(c.get("expected", math.nan)),
                }
            )
            for c in data["cells"]
        ]
        return cls(
            cells=cells,
            runs=[FaultRun(**r) for r in data["runs"]],
            expectations={k: dict(v) for k, v in data.get("expectations", {}).items()},
            faults=dict(data.get("faults", {})),
            provenance=dict(data.get("provenance", {})),
            not_applicable={k: dict(v) for k, v in data.get("not_applicable", {}).items()},
            late_expectations={k: dict(v) for k, v in data.get("late_expectations", {}).items()},
        )


def _json_cell(c: Cell) -> dict[str, Any]:
    out = asdict(c)
    for k in ("value", "tolerance"):
        out[k] = out[k] if math.isfinite(out[k]) else repr(out[k])  # JSON has no nan / inf
    return out


def merge_matrices(
    previous: Matrix, current: Matrix, expectations: Mapping[str, Mapping[str, str]]
) -> Matrix:
    """``current`` with the rows of ``previous`` it did not run kept (``sphval sensitivity --update``).

    A row is a (case, fault) pair with its cells and runs: the rows ``current`` ran replace the previous
    ones whole, and a fault ``current`` finds n/a on a case drops that case's previous row of it; every
    kept row records the commit it was measured at (``FaultRun.commit``), so that the rendered matrix says
    which rows are older. ``expectations`` (the whole file) are re-applied to every
    case of the merged matrix.
    """
    # A row is replaced by what ``current`` says of it: its runs, or that the fault cannot act on the case
    # (an n/a row is not run, and an older run of it is no row of the case any more).
    ran = {(r.case, r.fault) for r in current.runs}
    ran |= {(case, fault) for case, faults in current.not_applicable.items() for fault in faults}
    old_commit = str(previous.provenance.get("git_commit", "?"))
    new_commit = str(current.provenance.get("git_commit", "?"))
    kept_runs = [
        FaultRun(**{**asdict(r), "commit": r.commit or old_commit})
        for r in previous.runs
        if (r.case, r.fault) not in ran
    ]
    runs = [FaultRun(**{**asdict(r), "commit": r.commit or new_commit}) for r in current.runs] + kept_runs
    cells = current.cells + [c for c in previous.cells if (c.case, c.fault) not in ran]
    order = list(dict.fromkeys([*previous.cases, *current.cases]))
    faults = list(dict.fromkeys(r.fault for r in [*previous.runs, *current.runs]))
    runs.sort(key=lambda r: (order.index(r.case), faults.index(r.fault)))
    cells.sort(key=lambda c: (order.index(c.case), faults.index(c.fault)))
    merged = Matrix(
        cells=cells,
        runs=runs,
        expectations={k: dict(v) for k, v in expectations.items() if k in order},
        faults={**previous.faults, **current.faults},
        provenance={
            **current.provenance,
            "kept_rows_from": sorted({r.commit for r in kept_runs}),
        },
        not_applicable={**previous.not_applicable, **current.not_applicable},
        late_expectations={
            case: {f: why for f, why in faults.items() if (case, f) not in ran}
            for case, faults in previous.late_expectations.items()
        }
        | current.late_expectations,
    )
    return merged
