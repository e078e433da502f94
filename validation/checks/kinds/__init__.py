"""The reference kinds: one module per kind, each owning its schema, metric, evaluator, overlay and rows.

A case's ``references:`` entries are validated as :data:`Reference`, a union discriminated on the field
``reference``; each entry becomes an instance of one kind's class, whose methods evaluate it
(:meth:`~validation.checks.base.CheckSpec.evaluate`), refuse a case it cannot apply to
(:meth:`~validation.checks.base.CheckSpec.check_case`), draw its reference on the report's figures
(:meth:`~validation.checks.base.CheckSpec.overlay`) and give the comparison table its reference values
(:meth:`~validation.checks.base.CheckSpec.report_cells`).

A new kind is one new module here and one line in :data:`KINDS`.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Field

from validation.checks.base import CheckSpec
from validation.checks.kinds.body_motion import BodyMotion
from validation.checks.kinds.elliptical_drop_axes import EllipticalDropAxes
from validation.checks.kinds.energy_budget import EnergyBudget
from validation.checks.kinds.equalisation_time import EqualisationTime
from validation.checks.kinds.face_pressure import FacePressure
from validation.checks.kinds.final_kinetic_energy import FinalKineticEnergy
from validation.checks.kinds.final_level import FinalLevel
from validation.checks.kinds.fluid_compression import FluidCompression
from validation.checks.kinds.fluid_volume import FluidVolume
from validation.checks.kinds.hydrostatic_bottom_pressure import HydrostaticBottomPressure
from validation.checks.kinds.hydrostatic_pressure import HydrostaticPressure
from validation.checks.kinds.kinetic_energy_rest import KineticEnergyRest
from validation.checks.kinds.levels_kept import LevelsKept
from validation.checks.kinds.lumped_levels import LumpedLevels
from validation.checks.kinds.manufactured_solution import ManufacturedSolution
from validation.checks.kinds.martin_moyce_front import MartinMoyceFront
from validation.checks.kinds.momentum_conservation import MomentumConservation
from validation.checks.kinds.poiseuille_profile import PoiseuilleProfile
from validation.checks.kinds.released_energy import ReleasedEnergy
from validation.checks.kinds.ritter_depth import RitterDepth
from validation.checks.kinds.ritter_front import RitterFront
from validation.checks.kinds.ritter_velocity import RitterVelocity
from validation.checks.kinds.settling_time import SettlingTime
from validation.checks.kinds.standing_wave_decay import StandingWaveDecay
from validation.checks.kinds.standing_wave_frequency import StandingWaveFrequency
from validation.checks.kinds.surface_flatness import SurfaceFlatness
from validation.checks.kinds.swe_levels import SWELevels
from validation.checks.kinds.swe_velocity import SWEVelocity
from validation.checks.kinds.taylor_green_decay import TaylorGreenDecay
from validation.checks.kinds.taylor_green_velocity import TaylorGreenVelocity
from validation.checks.kinds.wall_containment import WallContainment

#: Every kind, in the order the README lists them.
KINDS: tuple[type[CheckSpec], ...] = (
    HydrostaticPressure,
    HydrostaticBottomPressure,
    KineticEnergyRest,
    SurfaceFlatness,
    WallContainment,
    FluidVolume,
    FluidCompression,
    MartinMoyceFront,
    RitterFront,
    RitterDepth,
    RitterVelocity,
    SWELevels,
    SWEVelocity,
    FinalLevel,
    FinalKineticEnergy,
    SettlingTime,
    EnergyBudget,
    ReleasedEnergy,
    LumpedLevels,
    EqualisationTime,
    PoiseuilleProfile,
    TaylorGreenVelocity,
    TaylorGreenDecay,
    ManufacturedSolution,
    MomentumConservation,
    FacePressure,
    LevelsKept,
    BodyMotion,
    StandingWaveFrequency,
    StandingWaveDecay,
    EllipticalDropAxes,
)

#: A ``references:`` entry: one of the kinds, chosen by its ``reference`` field.
Reference = Annotated[Union[KINDS], Field(discriminator="reference")]  # noqa: UP007 - a union of a tuple


def kind_name(cls: type[CheckSpec]) -> str:
    """The ``reference:`` value of a kind's class."""
    return cls.model_fields["reference"].annotation.__args__[0]


#: The kinds by their ``reference:`` name, with what each compares.
REFERENCE_KINDS: dict[str, str] = {kind_name(k): k.SUMMARY for k in KINDS}
