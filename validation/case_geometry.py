"""Quantities a case's geometry implies, each computed in one place.

The floor, the left wall, the water depth, a named fluid column's width and height, the mean level in a
region, the gap between two regions, the opening of a named gate: the check kinds, the report and the
adapters of solvers that see the case in a reduced form (the 1D shallow-water model) all ask here.

Pure functions of a validated case (:class:`validation.case.Case`; this module is below it and reads it
only through its attributes). Parts are found by name (:func:`part`), never by position.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from validation.case import Case, FluidBlock, MovingBody, Region


class NotApplicable(Exception):  # noqa: N818 - a verdict, not an error
    """The reference (or solver) does not apply to this case or run; the message says why."""


def floor(case: Case) -> float:
    """Height y [m] of the lowest tank floor (the datum of water depths and levels)."""
    return case.domain()[2]


def left_wall(case: Case) -> float:
    """x [m] of the leftmost inner tank wall (the back wall of a dam break)."""
    return case.domain()[0]


def right_wall(case: Case) -> float:
    """x [m] of the rightmost inner tank wall."""
    return case.domain()[1]


def water_depth(case: Case) -> float:
    """Initial water depth H [m]: the top of the highest fluid block above the lowest tank floor."""
    return max(b.origin[1] + b.size[1] for b in case.fluid_blocks) - floor(case)


def surface_height(case: Case) -> float:
    """Height y [m] of the initial (still) free surface, floor + H."""
    return floor(case) + water_depth(case)


def fluid_area(case: Case) -> float:
    """Initial fluid area [m^2] (volume per metre of width in 2D): the sum of the fluid blocks' areas."""
    return float(sum(b.size[0] * b.size[1] for b in case.fluid_blocks))


def fluid_centroid_height(case: Case) -> float:
    """Height y [m] of the initial fluid's centre of area (of mass, for uniform density): the blocks'
    area-weighted mid-heights."""
    return float(sum(b.size[0] * b.size[1] * (b.origin[1] + 0.5 * b.size[1]) for b in case.fluid_blocks)) / (
        fluid_area(case)
    )


def part(case: Case, name: str) -> Any:
    """The geometry part called ``name``; :class:`KeyError` naming it when there is none."""
    for p in case.geometry:
        if p.name == name:
            return p
    raise KeyError(f"no part named {name!r}")


def region(case: Case, name: str) -> Region:
    """The probe region called ``name``."""
    for r in case.probes.regions:
        if r.name == name:
            return r
    raise KeyError(f"no region named {name!r}")


def column_width(case: Case, column: str) -> float:
    """Width a [m] of the fluid block ``column``, measured from the left wall to its right face."""
    block: FluidBlock = part(case, column)
    return block.origin[0] + block.size[0] - left_wall(case)


def column_height(case: Case, column: str) -> float:
    """Height h0 [m] of the fluid block ``column``'s top above the floor."""
    block: FluidBlock = part(case, column)
    return block.origin[1] + block.size[1] - floor(case)


def region_length(r: Region) -> float:
    """Length x_max - x_min [m] of a region."""
    return r.x_max - r.x_min


def level_from_volume(volume: np.ndarray | float, r: Region) -> np.ndarray | float:
    """Mean level [m] of a region from its fluid volume per metre of width [m^2]: volume / length."""
    return volume / region_length(r)


def rest_energy_scale(case: Case, mass: float) -> float:
    """The energy scale m g H [J/m] of still water of mass ``mass`` [kg/m] and the case's depth H."""
    return mass * case.gravity * water_depth(case)


def region_gap(upstream: Region, downstream: Region) -> float:
    """Gap [m] between two regions (the thickness of the wall or gate between two tanks), >= 0."""
    return max(downstream.x_min - upstream.x_max, 0.0)


def initial_level(case: Case, r: Region) -> float:
    """Mean initial water level in a region [m]: fluid-block area inside it over its length."""
    area = 0.0
    for block in case.fluid_blocks:
        overlap = min(r.x_max, block.origin[0] + block.size[0]) - max(r.x_min, block.origin[0])
        area += max(overlap, 0.0) * block.size[1]
    return area / region_length(r)


def gauges_in(case: Case, r: Region) -> list[str]:
    """Names of the case's water-level gauges with x_min <= x < x_max in region ``r``."""
    return [g.name for g in case.probes.gauges if r.x_min <= g.x < r.x_max]


def inside_tanks(case: Case, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Whether each point (x, y) lies inside a tank: between its walls and above its floor."""
    inside = np.zeros(np.shape(x), dtype=bool)
    for t in case.tanks:
        inside |= (x >= t.origin[0]) & (x <= t.origin[0] + t.size[0]) & (y >= t.origin[1])
    return inside


def gate_opening(case: Case, gate: str | None = None) -> Callable[[float], float]:
    """Opening a(t) [m] of the moving body ``gate`` above the tank floor (its table, linear).

    Without a name, the case's only moving body is the gate (NotApplicable if it has none or several).
    """
    if gate is None:
        bodies = case.moving_bodies
        if len(bodies) != 1:
            raise NotApplicable(
                "the case has no gate" if not bodies else "the case has several moving bodies: name the gate"
            )
        body: MovingBody = bodies[0]
    else:
        body = part(case, gate)
    base = floor(case)
    return lambda t: max(body.origin[1] + body.displacement(t)[1] - base, 0.0)
