"""``manufactured:``, the manufactured solution a case runs under (its source terms added by the solver).

The solution's name is one of :data:`validation.theory.manufactured.SOLUTIONS`; an unknown name is refused
when the case is loaded, with the known ones listed. The channel of the solution is the case's domain box
(periodic in x over its width, walls at its bottom and top, which must be y = 0 and the box's top); the
fluid's initial velocity and density are the solution's at t = 0 (so the case gives no ``initial:`` fields),
and its EOS, density, sound speed and viscosity are the case's fluid's (docs/code_verification.md, section
10).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pydantic import Field, field_validator

from reference_solver.sources import SourceParams
from validation.schema.names import unknown_name
from validation.schema.parts import StrictModel
from validation.theory.manufactured import SOLUTIONS, parameters

if TYPE_CHECKING:
    from validation.schema.view import CaseView


class Manufactured(StrictModel):
    """A manufactured solution of the walled channel and its amplitudes."""

    solution: str = Field(
        description="The manufactured solution (validation/theory/manufactured.py): "
        + "; ".join(f"{name}: {what}" for name, what in SOLUTIONS.items())
        + "."
    )
    velocity: float = Field(gt=0.0, description="U, the velocity amplitude of the stream function [m/s].")
    pressure: float = Field(ge=0.0, description="P, the pressure's peak above the background [Pa].")
    background: float = Field(
        0.0, ge=0.0, description="P_b, the background pressure, the walls' own (p >= P_b everywhere) [Pa]."
    )

    @field_validator("solution")
    @classmethod
    def _known(cls, v: str) -> str:
        if v not in SOLUTIONS:
            raise ValueError(unknown_name("manufactured solution", v, SOLUTIONS))
        return v


def solution_parameters(case: CaseView) -> SourceParams:
    """The compiled formulas' parameters of ``case``'s manufactured solution: its amplitudes, the channel of
    the domain box (period its width, walls its bottom and top) and the case's fluid (EOS, rho0, c0, nu)."""
    m = case.manufactured
    if m is None:
        raise ValueError(f"case {case.name} has no manufactured solution")
    x0, x1, y0, y1 = case.space.box
    p1, p2 = case.fluid.eos.solver_parameters()
    return parameters(
        m.solution,
        velocity=m.velocity,
        pressure=m.pressure,
        background=m.background,
        length=x1 - x0,
        height=y1 - y0,
        rho0=case.fluid.rho0,
        c0=case.c0,
        eos=case.fluid.eos.kind,
        eos_p1=p1,
        eos_p2=p2,
        viscosity=case.fluid.viscosity,
    )
