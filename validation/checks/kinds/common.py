"""What several kinds share: name checks against the case, observables, and the two-tank roles.

A kind that reads a gauge, a probe, a region or a global quantity checks here that its case has it
(:func:`known_names`, :func:`needs_quantity`), so a check that cannot apply is refused when the case is
loaded. :class:`TransferRoles` and :class:`GateRoles` are the named roles of a transfer between two tanks:
``upstream`` and ``downstream`` regions, and the ``gate`` between them; :class:`TaylorGreenRole` the
amplitude and wavenumber of a periodic vortex. :func:`fluid_snapshot` gives a kind the fluid particles of
one snapshot.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr
from pydantic import Field

from validation.checks.base import CheckSpec, MissingData, Problem
from validation.results.stop import StopReason
from validation.schema import geometry as geo
from validation.schema.expressions import ExpressionError, ExpressionStr
from validation.schema.geometry import NotApplicable
from validation.theory.energy_budget import GateTransfer, gate_transfer_final_state
from validation.theory.two_tank import TwoTankResult, solve_two_tank

if TYPE_CHECKING:
    from validation.schema.parts import Region
    from validation.schema.view import CaseView

REFERENCE_COLOUR = "#222222"
"""Colour of every reference curve in the report's figures."""

WINDOW_COLOUR = "#f2e6b3"
"""Shading of a check's time window."""

_NOUNS = {"gauges": "gauge", "points": "point probe", "regions": "region", "tracked": "tracked particle"}


def known_names(case: CaseView, kind: str, names: list[str] | str, field: str) -> list[Problem]:
    """Problems for the names in ``names`` that are not ``probes.<kind>`` of the case."""
    have = {p.name for p in getattr(case.probes, kind)}
    if isinstance(names, str):
        return [] if names in have else [((field,), f"{names!r} is not a {_NOUNS[kind]} of this case")]
    return [
        ((field, m), f"{nm!r} is not a {_NOUNS[kind]} of this case")
        for m, nm in enumerate(names)
        if nm not in have
    ]


def needs_quantity(case: CaseView, quantity: str) -> list[Problem]:
    """A problem when the case does not record the global quantity ``quantity``."""
    if quantity in case.probes.global_quantities:
        return []
    return [(("reference",), f"this kind reads {quantity!r}: add it to probes.global_quantities")]


def needs_part(case: CaseView, name: str, kind: str, field: str) -> list[Problem]:
    """A problem when the case has no geometry part ``name`` of kind ``kind`` (``fluid_block``, ...)."""
    try:
        p = geo.part(case, name)
    except KeyError:
        return [((field,), f"{name!r} is not a part of this case")]
    if p.kind != kind:
        return [((field,), f"{name!r} is a {p.kind}, not a {kind}")]
    return []


def require(ds: xr.Dataset, *names: str) -> None:
    """NotApplicable when the solver's results lack one of ``names`` (it does not produce them)."""
    missing = [n for n in names if n not in ds]
    if missing:
        raise NotApplicable(f"the solver does not record {', '.join(missing)}")


def finished(ds: xr.Dataset) -> None:
    """NotApplicable unless the run reached its end time (or the case's steady-state stop)."""
    stop = StopReason.of(ds.attrs, default="")
    if not stop.completed:
        raise MissingData(f"the run did not finish ({stop}); there is no final state")


def shade(ax: Any, window: tuple[float, float] | None) -> None:
    """Shade a check's time window on a time axis."""
    if window is not None:
        ax.axvspan(*window, color=WINDOW_COLOUR, alpha=0.35, lw=0, zorder=0)


class ColumnRole(CheckSpec):
    """A dam break: the fluid block ``column`` collapses away from the left wall."""

    column: str = Field(description="The fluid block that is the collapsing column (a named part).")

    def check_case(self, case: CaseView) -> list[Problem]:
        return super().check_case(case) + needs_part(case, self.column, "fluid_block", "column")

    def dam_break_domain(self, case: CaseView) -> list[Problem]:
        """Where a dry-bed dam-break reference holds: the column stands on the floor against the back (left)
        wall, and no other water lies on the bed downstream of it (a dry bed)."""
        if needs_part(case, self.column, "fluid_block", "column"):
            return []
        block = geo.part(case, self.column)
        problems: list[Problem] = []
        tol = 1e-9 * max(1.0, abs(geo.right_wall(case) - geo.left_wall(case)))
        if abs(block.origin[0] - geo.left_wall(case)) > tol or abs(block.origin[1] - geo.floor(case)) > tol:
            problems.append(
                (
                    ("column",),
                    f"column {self.column!r} must stand on the floor against the back wall, at "
                    f"({geo.left_wall(case):g}, {geo.floor(case):g}) m; it starts at "
                    f"({block.origin[0]:g}, {block.origin[1]:g}) m",
                )
            )
        dam = block.origin[0] + block.size[0]
        wet = [
            b.name for b in case.fluid_blocks if b.name != self.column and b.origin[0] + b.size[0] > dam + tol
        ]
        if wet:
            problems.append(
                (
                    ("column",),
                    f"the reference is a dry-bed dam break, but fluid block(s) {', '.join(wet)} lie "
                    f"downstream of the dam at x = {dam:g} m",
                )
            )
        return problems

    def far_wall_time(self, case: CaseView) -> float:
        """Time [s] Ritter's front x = a + 2 sqrt(g h0) t reaches the far (right) wall, where it reflects."""
        c0 = float(np.sqrt(case.gravity * self.column_height(case)))
        run_out = geo.right_wall(case) - geo.left_wall(case) - self.column_width(case)
        return run_out / (2.0 * c0) if c0 > 0.0 else float("inf")

    def far_wall_validity(self, case: CaseView, x: float) -> float:
        """Last time [s] the far wall leaves Ritter's fan at x [m] undisturbed.

        The front reaches the far wall at t_w (:meth:`far_wall_time`); the bore reflected there runs back
        against the oncoming flow, slower than c0 = sqrt(g h0) over the ground, so it cannot reach x before
        t_w + (x_wall - x) / c0.
        """
        c0 = float(np.sqrt(case.gravity * self.column_height(case)))
        back = max(geo.right_wall(case) - x, 0.0)
        return self.far_wall_time(case) + (back / c0 if c0 > 0.0 else float("inf"))

    def column_width(self, case: CaseView) -> float:
        """a [m], from the left wall to the column's right face."""
        return geo.column_width(case, self.column)

    def column_height(self, case: CaseView) -> float:
        """h0 [m], the column's top above the floor."""
        return geo.column_height(case, self.column)


class TransferRoles(CheckSpec):
    """A transfer between two tanks: the ``upstream`` (full) and ``downstream`` (receiving) regions."""

    upstream: str = Field(description="Region of the tank the water leaves (a name in probes.regions).")
    downstream: str = Field(description="Region of the tank the water enters (a name in probes.regions).")

    def check_case(self, case: CaseView) -> list[Problem]:
        problems = super().check_case(case)
        problems += known_names(case, "regions", self.upstream, "upstream")
        problems += known_names(case, "regions", self.downstream, "downstream")
        if problems:
            return problems
        a, b = self.regions(case)
        if a.name == b.name:
            problems.append((("downstream",), "upstream and downstream must be two regions"))
        elif a.x_max > b.x_min + 1e-12:
            problems.append((("downstream",), f"region {b.name!r} must lie downstream of {a.name!r}"))
        return problems

    def regions(self, case: CaseView) -> tuple[Region, Region]:
        return geo.region(case, self.upstream), geo.region(case, self.downstream)

    def transfer_state(self, case: CaseView) -> GateTransfer:
        """The communicating-vessels final state and the energy the transfer releases."""
        a, b = self.regions(case)
        return gate_transfer_final_state(
            h_A0=geo.initial_level(case, a),
            h_B0=geo.initial_level(case, b),
            L_A=geo.region_length(a),
            L_B=geo.region_length(b),
            gate_thickness=geo.region_gap(a, b),
            rho=case.fluid.rho0,
            g=case.gravity,
        )

    def region_levels(self, case: CaseView, ds: xr.Dataset) -> np.ndarray:
        """Mean levels (volume / length) [m] of the upstream and downstream regions, shape (time, 2)."""
        require(ds, "fluid_volume")
        a, b = self.regions(case)
        vol = ds["fluid_volume"].sel(region=[a.name, b.name]).values
        return np.column_stack([geo.level_from_volume(vol[:, 0], a), geo.level_from_volume(vol[:, 1], b)])


class GateRoles(TransferRoles):
    """A transfer through the moving body ``gate`` between the two regions."""

    gate: str = Field(description="The moving body whose opening lets the water through (a named part).")

    def check_case(self, case: CaseView) -> list[Problem]:
        return super().check_case(case) + needs_part(case, self.gate, "moving_body", "gate")

    def lumped_model(self, case: CaseView, t_end: float, output_dt: float) -> TwoTankResult:
        """The lumped two-tank ODE (Swamee 1992 discharge) for the case's tanks and gate law.

        The solution is a pure function of the tanks, the gate's motion, the times and gravity; it is
        solved once per process for each such set (every check and table of a case asks for it) and its
        arrays are returned read-only.
        """
        a, b = self.regions(case)
        args = (
            geo.region_length(a),
            geo.region_length(b),
            geo.initial_level(case, a),
            geo.initial_level(case, b),
        )
        body = geo.part(case, self.gate)
        key = (*args, body.model_dump_json(), geo.floor(case), t_end, output_dt, case.gravity)
        result = _LUMPED_SOLUTIONS.get(key)
        if result is None:
            result = solve_two_tank(
                *args, geo.gate_opening(case, self.gate), t_end=t_end, output_dt=output_dt, g=case.gravity
            )
            for values in (result.time, result.h_a, result.h_b, result.discharge):
                values.setflags(write=False)
            if len(_LUMPED_SOLUTIONS) >= _LUMPED_CACHE_SIZE:
                _LUMPED_SOLUTIONS.pop(next(iter(_LUMPED_SOLUTIONS)))
            _LUMPED_SOLUTIONS[key] = result
        return result


_LUMPED_CACHE_SIZE = 16
_LUMPED_SOLUTIONS: dict[tuple[Any, ...], TwoTankResult] = {}
"""The lumped ODE's solutions of this process by their inputs (``GateRoles.lumped_model``)."""


def needs_snapshot(case: CaseView, time: float, field: str = "time") -> list[Problem]:
    """A problem unless the case writes a particle snapshot at ``time`` [s]."""
    times = case.probes.snapshot_schedule(case.t_end)
    if any(abs(t - time) <= 1e-9 * max(1.0, case.t_end) for t in times):
        return []
    return [((field,), f"the case writes no snapshot at t = {time} s: add it to probes.snapshot_times")]


def fluid_snapshot(ctx: Any, time: float) -> dict[str, np.ndarray]:
    """The fluid particles' x, y, vx, vy, rho (and p where the solver writes it; float64) of the snapshot at
    ``time``, and its time ``t``.

    NotApplicable when the solver writes no snapshots; MissingData when none lies within one output
    interval of ``time`` (the run stopped before it).
    """
    snaps = ctx.snapshots
    if snaps is None:
        raise NotApplicable("the solver writes no particle snapshots")
    times = snaps["snapshot_time"].values
    k = int(np.argmin(np.abs(times - time))) if times.size else -1
    if k < 0 or abs(times[k] - time) > ctx.case.probes.output_dt:
        raise MissingData(f"no snapshot at t = {time} s")
    fluid = snaps["kind"].values == 0
    names = ("x", "y", "vx", "vy", "rho", *(("p",) if "p" in snaps else ()))
    out = {name: snaps[name].values[k, fluid].astype(np.float64) for name in names}
    out["t"] = np.float64(times[k])
    return out


class TaylorGreenRole(CheckSpec):
    """A doubly periodic Taylor-Green vortex: its amplitude U and wavenumber k, from the case's constants.

    The case must be periodic in x and y over a box of whole periods 2 pi / k (else the field is not an
    exact solution on it; :func:`validation.theory.taylor_green.kinetic_energy` refuses it too).
    """

    amplitude: ExpressionStr = Field(
        description="Velocity amplitude U [m/s] (a number or the case's constants)."
    )
    wavenumber: ExpressionStr = Field(description="Wavenumber k [1/m] (a number or the case's constants).")

    def check_case(self, case: CaseView) -> list[Problem]:
        problems = super().check_case(case)
        values = {}
        for field in ("amplitude", "wavenumber"):
            try:
                values[field] = geo.case_value(case, getattr(self, field))
            except ExpressionError as exc:
                problems.append(((field,), str(exc)))
        if not (case.periodic("x") and case.periodic("y")):
            problems.append((("reference",), "the Taylor-Green vortex needs a domain periodic in x and y"))
        elif "wavenumber" in values:
            x0, x1, y0, y1 = case.domain()
            period = 2.0 * np.pi / values["wavenumber"]
            for side in (x1 - x0, y1 - y0):
                n = side / period
                if round(n) < 1 or abs(n - round(n)) > 1e-9 * n:
                    problems.append(
                        (
                            ("wavenumber",),
                            f"the box side {side} m is not a whole number of periods {period:.6g} m",
                        )
                    )
        if case.fluid.viscosity <= 0.0:
            problems.append((("reference",), "the viscous Taylor-Green vortex needs fluid.viscosity > 0"))
        return problems

    def parameters(self, case: CaseView) -> tuple[float, float, float]:
        """(U [m/s], k [1/m], nu [m^2/s])."""
        return (
            geo.case_value(case, self.amplitude),
            geo.case_value(case, self.wavenumber),
            case.fluid.viscosity,
        )
