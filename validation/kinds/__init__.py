"""The reference kinds: one module per kind, each owning its schema, metric, evaluator, overlay and rows.

A case's ``references:`` entries are validated as :data:`Reference`, a union discriminated on the field
``reference``; each entry becomes an instance of one kind's class, whose methods evaluate it
(:meth:`~validation.checks.CheckSpec.evaluate`), refuse a case it cannot apply to
(:meth:`~validation.checks.CheckSpec.check_case`), draw its reference on the report's figures
(:meth:`~validation.checks.CheckSpec.overlay`) and give the comparison table its reference values
(:meth:`~validation.checks.CheckSpec.report_cells`).

A new kind is one new module here and one line in :data:`KINDS`.
"""

from __future__ import annotations

from typing import Annotated, Union

from pydantic import Field

from validation.checks import CheckSpec
from validation.kinds.body_motion import BodyMotion
from validation.kinds.elliptical_drop_axes import EllipticalDropAxes
from validation.kinds.energy_budget import EnergyBudget
from validation.kinds.equalisation_time import EqualisationTime
from validation.kinds.face_pressure import FacePressure
from validation.kinds.final_kinetic_energy import FinalKineticEnergy
from validation.kinds.final_level import FinalLevel
from validation.kinds.fluid_compression import FluidCompression
from validation.kinds.fluid_volume import FluidVolume
from validation.kinds.hydrostatic_bottom_pressure import HydrostaticBottomPressure
from validation.kinds.hydrostatic_pressure import HydrostaticPressure
from validation.kinds.kinetic_energy_rest import KineticEnergyRest
from validation.kinds.levels_kept import LevelsKept
from validation.kinds.lumped_levels import LumpedLevels
from validation.kinds.martin_moyce_front import MartinMoyceFront
from validation.kinds.poiseuille_profile import PoiseuilleProfile
from validation.kinds.released_energy import ReleasedEnergy
from validation.kinds.ritter_depth import RitterDepth
from validation.kinds.ritter_front import RitterFront
from validation.kinds.ritter_velocity import RitterVelocity
from validation.kinds.settling_time import SettlingTime
from validation.kinds.standing_wave_decay import StandingWaveDecay
from validation.kinds.standing_wave_frequency import StandingWaveFrequency
from validation.kinds.surface_flatness import SurfaceFlatness
from validation.kinds.swe_levels import SWELevels
from validation.kinds.swe_velocity import SWEVelocity
from validation.kinds.taylor_green_decay import TaylorGreenDecay
from validation.kinds.taylor_green_velocity import TaylorGreenVelocity
from validation.kinds.wall_containment import WallContainment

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
