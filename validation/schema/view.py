"""The case as the checks see it: a protocol below the checks, so that the case model can sit above them.

:class:`validation.case.Case` assembles each reference kind's schema (:mod:`validation.checks.kinds`) into the
discriminated union of its ``references:``, so the case model must import the kinds. A kind in turn reads the
case it is handed (its gravity, probes, fluid, geometry). Typing the kinds against :class:`CaseView`, which
names only the parts of the schema below them, keeps the import graph without a circle: the checks import the
schema's parts and this protocol, and the case model imports the checks. ``Case`` satisfies ``CaseView``
structurally; a test checks that every attribute named here exists on it.
"""

from __future__ import annotations

from typing import Any, Protocol

from validation.schema.parts import (
    Convergence,
    DomainBox,
    Fluid,
    FluidBlock,
    InitialFields,
    MovingBody,
    Numerics,
    Part,
    Plate,
    Probes,
    Tank,
    Vec2,
)


class CaseView(Protocol):
    """What a check, a functional, a comparison or a geometry function may read of a loaded case."""

    name: str
    description: str
    gravity: float
    body_force: Vec2
    t_end: float
    fluid: Fluid
    space: DomainBox | None
    constants: dict[str, float | str]
    initial: InitialFields
    manufactured: Any
    geometry: list[Part]
    probes: Probes
    numerics: Numerics
    references: list[Any]
    functionals: list[Any]
    comparisons: list[Any]
    input_uncertainties: list[Any]
    ensemble: Any
    convergence: Convergence

    @property
    def c0(self) -> float: ...

    @property
    def tanks(self) -> list[Tank]: ...

    @property
    def fluid_blocks(self) -> list[FluidBlock]: ...

    @property
    def moving_bodies(self) -> list[MovingBody]: ...

    @property
    def plates(self) -> list[Plate]: ...

    def parts(self, kind: type) -> list: ...

    def periodic(self, axis: str) -> bool: ...

    def domain(self) -> tuple[float, float, float, float]: ...

    def model_copy(self, *, update: dict[str, Any] | None = None, deep: bool = False) -> Any: ...
