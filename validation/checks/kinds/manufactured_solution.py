"""``manufactured_solution``: the particle velocity or pressure against the case's manufactured solution.

The case declares a manufactured solution (``manufactured:``, :mod:`validation.schema.manufactured`), whose
source terms the solver adds, so that the solution's fields (:mod:`validation.theory.manufactured`; Roache
2002; Negi & Ramachandran 2022, arXiv:2208.10848) are an exact solution of the forced equations and satisfy
the wall condition exactly. Metric: the relative discrete L2 error of the fluid particles' velocity (vx, vy)
or pressure p against the solution at their positions (the pressure above the solution's background P_b,
so that the error is relative to the pressure's variation, not to P_b), at the snapshot nearest ``time``
(volume weights m / rho, :func:`validation.checks.fields.relative_l2_error`), evaluated at the snapshot's
own time. The
detail line also gives the error over the near-wall band (particles within one kernel support of a wall),
where the wall model acts, relative to the band's own norm (``near_wall``), and the shares of the band and of
the rest in the error, relative to the whole field's norm (``near_wall_share``, ``interior_share``: their
squares add up to the error's), so that a wall error shows where it is.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

import numpy as np
from pydantic import Field

from reference_solver.kernels import KERNEL_RADIUS
from validation.checks.base import CheckContext, CheckSpec, Outcome, Problem
from validation.checks.fields import relative_l2_error
from validation.checks.kinds.common import fluid_snapshot, needs_snapshot
from validation.schema.geometry import NotApplicable
from validation.schema.manufactured import solution_parameters
from validation.theory.manufactured import fields as manufactured_fields

if TYPE_CHECKING:
    from validation.schema.view import CaseView


class ManufacturedSolution(CheckSpec):
    """Relative L2 of the particle velocity or pressure against the manufactured solution at one time."""

    reference: Literal["manufactured_solution"]
    metric: Literal["relative_l2"] = "relative_l2"
    field: Literal["velocity", "pressure"] = Field(
        description="The field compared: the velocity (vx, vy) [m/s] or the pressure p [Pa]."
    )
    time: float = Field(gt=0.0, description="Time [s] of the snapshot compared (one of the snapshot times).")

    SUMMARY = (
        "particle velocity or pressure against the case's manufactured solution (Roache 2002; Negi & "
        "Ramachandran 2022) at a time"
    )
    NOT_APPLICABLE_WHEN = (
        "the solver writes no particle snapshots (a mesh solver)",
        "the solver writes no particle pressure (field: pressure)",
    )

    def check_case(self, case: CaseView) -> list[Problem]:
        problems = super().check_case(case) + needs_snapshot(case, self.time)
        if case.manufactured is None:
            problems.append((("reference",), "the case declares no manufactured solution (manufactured:)"))
        return problems

    def evaluate(self, ctx: CheckContext) -> Outcome:
        snap = fluid_snapshot(ctx, self.time)
        case = ctx.case
        sp = solution_parameters(case)
        exact = manufactured_fields(snap["x"], snap["y"], float(snap["t"]), sp)
        if self.field == "velocity":
            values = np.column_stack([snap["vx"], snap["vy"]])
            reference = exact[:2].T
        else:
            if "p" not in snap:
                raise NotApplicable("the solver writes no particle pressure")
            values, reference = snap["p"] - sp.background, exact[2] - sp.background
        error = relative_l2_error(values, reference, mass=1.0, density=snap["rho"])
        support = self.support(case, ctx.dx)
        height = sp.height
        band = (snap["y"] < support) | (snap["y"] > height - support)
        volume = 1.0 / snap["rho"]
        exact2 = volume * np.sum(np.reshape(reference, (volume.size, -1)) ** 2, axis=1)
        squared = volume * np.sum(np.reshape(values - reference, (volume.size, -1)) ** 2, axis=1)
        norm = np.sum(exact2)
        parts = {
            "near_wall_share": float(np.sqrt(np.sum(squared[band]) / norm)),
            "interior_share": float(np.sqrt(np.sum(squared[~band]) / norm)),
            "near_wall": float(np.sqrt(np.sum(squared[band]) / np.sum(exact2[band])))
            if band.any()
            else np.nan,
        }
        detail = (
            f"{snap['x'].size} fluid particles at t = {float(snap['t']):.4g} s; within {support:.3g} m of a "
            f"wall ({int(band.sum())}): {parts['near_wall']:.3g} of the band's own norm; shares of the "
            f"field's norm: {parts['near_wall_share']:.3g} near the walls, {parts['interior_share']:.3g} "
            "the rest"
        )
        return error, detail, parts

    @staticmethod
    def support(case: CaseView, dx: float) -> float:
        """The width of the near-wall band [m]: one kernel support of the run at ``dx`` (its h rule)."""
        return KERNEL_RADIUS[case.numerics.kernel] * case.convergence.h_over_dx_at(dx, case.numerics) * dx
