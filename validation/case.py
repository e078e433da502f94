"""The case file: one physical case, solver-independent, as validated data.

A case is a YAML file in ``cases/``. It is untrusted input: it is read with ``yaml.safe_load``, validated
by the pydantic models (the parts in :mod:`validation.schema.parts`, the checks in
:mod:`validation.checks.kinds`; unknown keys rejected, every field typed and documented with its unit) and by
the cross-field rules of
:func:`_check_consistency`, among them each check's own :meth:`~validation.checks.base.CheckSpec.check_case`,
before anything runs. A bad file raises
:class:`CaseError`, whose message names the file, the field path (``geometry[2].motion[3]``) and, where
the YAML gives it, the line.

SI units throughout: metres, seconds, kilograms, pascals. Lengths in 2D are in the (x, y) plane, y up.

>>> case = load_case(CASES_DIR / "hydrostatic_tank.yaml")
>>> case.name, case.dimension
('hydrostatic_tank', 2)
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import Field, ValidationError

from validation.checks.base import CheckSpec, ConvergenceCheck  # noqa: F401 - ConvergenceCheck re-exported
from validation.checks.comparisons import Comparison, check_comparisons
from validation.checks.functionals import FUNCTIONAL_KINDS, Functional, check_functionals
from validation.checks.kinds import REFERENCE_KINDS, Reference
from validation.schema.ensemble import Ensemble
from validation.schema.expressions import ExpressionError, compile_expression
from validation.schema.geometry import case_constants, given_constants  # noqa: F401 - part of the interface
from validation.schema.manufactured import Manufactured
from validation.schema.names import close_match, unknown_name
from validation.schema.parts import (  # noqa: F401 - the parts are part of the case module's interface
    EOS,
    Convergence,
    DeltaSPH,
    DomainBox,
    Fluid,
    FluidBlock,
    Gauge,
    GlobalQuantity,
    GrowingH,
    Health,
    InitialFields,
    LinearEOS,
    MieGruneisenEOS,
    MotionRow,
    MovingBody,
    Numerics,
    Part,
    Plate,
    PointProbe,
    Probes,
    Region,
    SoundSpeed,
    SteadyStop,
    StrictModel,
    TaitEOS,
    Tank,
    Tracked,
    Vec2,
)
from validation.schema.perturbations import InputUncertainty
from validation.schema.safe_yaml import YAMLRefused, load_bounded, read_bounded
from validation.schema.versions import REMOVED_KINDS, SCHEMA_VERSION, file_version, version_message
from validation.theory.manufactured import WALL_SLIP

CASES_DIR = Path(__file__).resolve().parent.parent / "cases"

# ------------------------------------------------------------------------------------------ references

#: A check of the case: one of the kinds of :mod:`validation.checks.kinds` (the name ``Check`` is the base of
#: all).
Check = CheckSpec


# ------------------------------------------------------------------------------------------------ case


class Case(StrictModel):
    """A validated case. Build it with :func:`load_case`, which also runs the cross-field checks."""

    schema_version: int = Field(
        SCHEMA_VERSION,
        ge=1,
        description="The case schema the file is written for (validation/schema/versions.py; missing: 1).",
    )
    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$", description="Case identifier.")
    description: str = Field(min_length=10, description="What the case is and why it matters.")
    dimension: Literal[2] = Field(2, description="Spatial dimension (2; 3 reserved).")
    gravity: float = Field(
        ge=0.0,
        description="Gravitational acceleration g [m/s^2], acting in -y; 0 for a case without gravity.",
    )
    body_force: Vec2 = Field(
        (0.0, 0.0),
        description="Body force per unit mass (fx, fy) [m/s^2], added to gravity (drives a channel).",
    )
    t_end: float = Field(gt=0.0, description="End time [s].")
    fluid: Fluid
    space: DomainBox | None = Field(
        None,
        alias="domain",
        description="The domain box and its periodic axes (needed by a case without tanks).",
    )
    constants: dict[str, float | str] = Field(
        default_factory=dict,
        description=(
            "Named constants of the initial fields and the checks: numbers or expressions of each other and "
            "of g, rho0, nu and c0 (the case's gravity, reference density, viscosity and sound speed)."
        ),
    )
    initial: InitialFields = Field(
        default_factory=InitialFields, description="Initial velocity, pressure and free-surface fields."
    )
    manufactured: Manufactured | None = Field(
        None,
        description=(
            "A manufactured solution whose source terms the solver adds; the fluid starts from it "
            "(validation/schema/manufactured.py)."
        ),
    )
    geometry: list[Part] = Field(min_length=1, description="Named parts of the case.")
    probes: Probes
    numerics: Numerics
    references: list[Reference] = Field(
        default_factory=list, description="Checks of this case, each of one reference kind."
    )
    functionals: list[Functional] = Field(default_factory=list, description="Solution functionals reported.")
    comparisons: list[Comparison] = Field(default_factory=list, description="Validation against data.")
    input_uncertainties: list[InputUncertainty] = Field(
        default_factory=list,
        description="Uncertain inputs, each run perturbed by +/- its standard uncertainty (u_input).",
    )
    ensemble: Ensemble | None = Field(
        None,
        description=(
            "The case's chaotic phase: its late checks are judged on an ensemble of runs with round-off-"
            "sized perturbations of the initial positions (validation/schema/ensemble.py)."
        ),
    )
    convergence: Convergence

    @property
    def c0(self) -> float:
        """Sound speed [m/s]."""
        return self.fluid.sound_speed.value

    def parts(self, kind: type) -> list:
        """The geometry parts of one kind, in file order."""
        return [p for p in self.geometry if isinstance(p, kind)]

    @property
    def tanks(self) -> list[Tank]:
        return self.parts(Tank)

    @property
    def fluid_blocks(self) -> list[FluidBlock]:
        return self.parts(FluidBlock)

    @property
    def moving_bodies(self) -> list[MovingBody]:
        return self.parts(MovingBody)

    @property
    def plates(self) -> list[Plate]:
        return self.parts(Plate)

    def periodic(self, axis: str) -> bool:
        """Whether the domain is periodic along ``axis`` (``"x"`` or ``"y"``)."""
        return self.space is not None and self.space.is_periodic(axis)

    def domain(self) -> tuple[float, float, float, float]:
        """Box (x_min, x_max, y_min, y_max) [m]: ``domain.box`` when the case gives one, else the bounding box
        of the tanks' inner regions."""
        if self.space is not None and self.space.box is not None:
            return self.space.box
        xs = [t.origin[0] for t in self.tanks] + [t.origin[0] + t.size[0] for t in self.tanks]
        ys = [t.origin[1] for t in self.tanks] + [t.origin[1] + t.size[1] for t in self.tanks]
        return min(xs), max(xs), min(ys), max(ys)


# ----------------------------------------------------------------------------------------------- errors


@dataclass(frozen=True)
class CaseIssue:
    path: str
    message: str
    line: int | None = None


class CaseError(ValueError):
    """A case file failed validation. ``str()`` lists every problem as ``file:line: path: message``."""

    def __init__(self, file: str | Path, issues: list[CaseIssue]) -> None:
        self.file = str(file)
        self.issues = issues
        lines = []
        for issue in issues:
            where = f"{self.file}:{issue.line}" if issue.line else self.file
            lines.append(f"{where}: {issue.path or '<case>'}: {issue.message}")
        super().__init__("\n".join(lines))


_PLAIN_KEY = re.compile(r"^[\w.\-]+$")


def _path_str(loc: tuple[Any, ...]) -> str:
    """``geometry[2].size``; a key that is empty or holds spaces or control characters is quoted,
    ``['\\r']``, so that the field stays visible on its line."""
    out = ""
    for item in loc:
        if isinstance(item, int):
            out += f"[{item}]"
        elif _PLAIN_KEY.match(str(item)):
            out += ("." if out else "") + str(item)
        else:
            out += f"[{str(item)!r}]"
    return out


def _clean_loc(loc: tuple[Any, ...]) -> tuple[Any, ...]:
    """Drop pydantic's discriminator tags (``geometry.2.tank.size`` -> ``geometry[2].size``)."""
    tags = {
        "fluid_block",
        "tank",
        "moving_body",
        "h_fixed",
        "h_growing",
        "plate",
        "tait",
        "linear",
        "mie_gruneisen",
        *REFERENCE_KINDS,
    }
    tags |= set(FUNCTIONAL_KINDS)
    return tuple(x for i, x in enumerate(loc) if not (isinstance(x, str) and x in tags and i > 0))


def _node_at(node: yaml.Node | None, loc: tuple[Any, ...]) -> yaml.Node | None:
    for key in loc:
        if isinstance(node, yaml.MappingNode):
            nxt = None
            for k, v in node.value:
                if isinstance(k, yaml.ScalarNode) and k.value == str(key):
                    nxt = v
                    break
            if nxt is None:
                return node
            node = nxt
        elif isinstance(node, yaml.SequenceNode) and isinstance(key, int):
            if key >= len(node.value):
                return node
            node = node.value[key]
        else:
            return node
    return node


def _unknown_tag(loc: tuple[Any, ...], ctx: dict[str, Any]) -> tuple[tuple[Any, ...], str]:
    """The field and message of a discriminator value that names no kind (``reference: ritter_frnt``)."""
    field = str(ctx.get("discriminator", "kind")).strip("'")
    known = [t.strip().strip("'") for t in str(ctx.get("expected_tags", "")).split(",") if t.strip()]
    what = "reference kind" if field == "reference" else f"{field}"
    tag = str(ctx.get("tag", ""))
    if field == "reference" and tag in REMOVED_KINDS:
        return (*loc, field), f"the reference kind {tag!r} is removed: use {REMOVED_KINDS[tag]}"
    return (*loc, field), unknown_name(what, tag, known)


def _line(root: yaml.Node | None, loc: tuple[Any, ...]) -> int | None:
    node = _node_at(root, loc)
    return None if node is None else node.start_mark.line + 1


def _duplicate_keys(node: yaml.Node | None, loc: tuple[Any, ...] = ()) -> list[CaseIssue]:
    issues: list[CaseIssue] = []
    if isinstance(node, yaml.MappingNode):
        seen: set[str] = set()
        for k, v in node.value:
            key = getattr(k, "value", None)
            if key in seen:
                issues.append(CaseIssue(_path_str(loc + (key,)), "duplicate key", k.start_mark.line + 1))
            seen.add(key)
            issues += _duplicate_keys(v, loc + (key,))
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            issues += _duplicate_keys(v, loc + (i,))
    return issues


# ------------------------------------------------------------------------------------ cross-field rules

MIN_PARTICLES_ACROSS = 4


def _inside(x: float, y: float, box: tuple[float, float, float, float], tol: float = 1e-9) -> bool:
    return box[0] - tol <= x <= box[1] + tol and box[2] - tol <= y <= box[3] + tol


def _check_consistency(case: Case) -> list[tuple[tuple[Any, ...], str]]:
    """Rules that span fields; each problem is (field location, message)."""
    problems: list[tuple[tuple[Any, ...], str]] = []
    names = [p.name for p in case.geometry]
    for i, p in enumerate(case.geometry):
        if names.count(p.name) > 1:
            problems.append((("geometry", i, "name"), f"duplicate part name {p.name!r}"))
    has_box = case.space is not None and case.space.box is not None
    if not case.tanks and not has_box:
        problems.append((("geometry",), "a case needs at least one tank, or a domain box (domain.box)"))
        return problems
    if not case.fluid_blocks:
        problems.append((("geometry",), "a case needs at least one fluid block"))
    domain = case.domain()
    spacings = [case.numerics.dx, *case.convergence.default, *case.convergence.nightly]
    coarsest = max(spacings)
    problems += _check_space(case, spacings)
    problems += _check_ladder_h(case, spacings)
    problems += _check_shifting(case)
    constants, constant_problems = _constants(case)
    problems += constant_problems
    if not constant_problems:
        problems += _check_initial(case, constants)
    for i, p in enumerate(case.geometry):
        if isinstance(p, FluidBlock):
            x0, y0 = p.origin
            x1, y1 = x0 + p.size[0], y0 + p.size[1]
            in_a_tank = any(
                t.origin[0] - 1e-9 <= x0
                and x1 <= t.origin[0] + t.size[0] + 1e-9
                and t.origin[1] - 1e-9 <= y0
                and y1 <= t.origin[1] + t.size[1] + 1e-9
                for t in case.tanks
            )
            if case.tanks and not in_a_tank:
                tanks = "; ".join(
                    f"{t.name!r} x [{t.origin[0]:g}, {t.origin[0] + t.size[0]:g}], "
                    f"y [{t.origin[1]:g}, {t.origin[1] + t.size[1]:g}]"
                    for t in case.tanks
                )
                problems.append(
                    (
                        ("geometry", i),
                        f"fluid block {p.name!r} (x [{x0:g}, {x1:g}], y [{y0:g}, {y1:g}] m) overlaps a wall "
                        f"or rises above the tank's top: it must lie inside a tank ({tanks} m)",
                    )
                )
            if has_box and not (_inside(x0, y0, domain) and _inside(x1, y1, domain)):
                problems.append((("geometry", i), f"fluid block {p.name!r} leaves the domain box"))
            for plate in case.plates:
                overlaps_x = x0 < plate.x_range[1] and plate.x_range[0] < x1
                crosses = y0 < plate.y - 1e-9 if plate.side == "below" else y1 > plate.y + 1e-9
                if overlaps_x and crosses:
                    problems.append(
                        (("geometry", i), f"fluid block {p.name!r} reaches into plate {plate.name!r}")
                    )
            for _j, body in enumerate(case.geometry):
                if isinstance(body, MovingBody):
                    bx0, by0 = body.origin
                    bx1, by1 = bx0 + body.size[0], by0 + body.size[1]
                    if x0 < bx1 and bx0 < x1 and y0 < by1 and by0 < y1:
                        problems.append(
                            (("geometry", i), f"fluid block {p.name!r} overlaps body {body.name!r}")
                        )
            for spacing in sorted(set(spacings)):
                for axis, length in (("width", p.size[0]), ("height", p.size[1])):
                    cells = length / spacing
                    if abs(cells - round(cells)) > 1e-6 * max(1.0, cells):
                        problems.append(
                            (
                                ("geometry", i, "size"),
                                f"fluid block {p.name!r}: {axis} {length} m is not a whole number of "
                                f"dx = {spacing} m cells (the lattice would lose water)",
                            )
                        )
            across = min(p.size) / coarsest
            if across < MIN_PARTICLES_ACROSS:
                problems.append(
                    (
                        ("numerics", "dx"),
                        f"spacing {coarsest} m leaves {across:.1f} particles across fluid block "
                        f"{p.name!r} (at least {MIN_PARTICLES_ACROSS} needed)",
                    )
                )
        if isinstance(p, MovingBody):
            ts = [row.t for row in p.motion]
            for k in range(1, len(ts)):
                if ts[k] <= ts[k - 1]:
                    problems.append((("geometry", i, "motion", k), f"motion times must increase ({ts[k]} s)"))
    box = f"x [{domain[0]:g}, {domain[1]:g}], y [{domain[2]:g}, {domain[3]:g}] m"
    for kind in ("gauges", "points", "tracked"):
        for k, probe in enumerate(getattr(case.probes, kind)):
            y = getattr(probe, "y", domain[2])
            if not _inside(probe.x, y, domain):
                at = f"x = {probe.x:g} m" if kind == "gauges" else f"({probe.x:g}, {y:g}) m"
                problems.append(
                    (("probes", kind, k), f"probe {probe.name!r} at {at} is outside the domain, {box}")
                )
    for k, region in enumerate(case.probes.regions):
        if region.x_min < domain[0] - 1e-9 or region.x_max > domain[1] + 1e-9:
            problems.append((("probes", "regions", k), f"region {region.name!r} leaves the domain, {box}"))
    for kind in ("gauges", "points", "tracked", "regions"):
        seen = [p.name for p in getattr(case.probes, kind)]
        for k, nm in enumerate(seen):
            if seen.count(nm) > 1:
                problems.append((("probes", kind, k, "name"), f"duplicate name {nm!r}"))
    if any(t < 0 or t > case.t_end for t in case.probes.snapshot_times):
        problems.append((("probes", "snapshot_times"), "snapshot times must lie in [0, t_end]"))
    if case.probes.output_dt > case.t_end:
        problems.append((("probes", "output_dt"), "output interval exceeds t_end"))
    check_names = [c.name for c in case.references]
    for k, check in enumerate(case.references):
        if check_names.count(check.name) > 1:
            problems.append((("references", k, "name"), f"duplicate check name {check.name!r}"))
        for loc, msg in check.check_case(case):
            problems.append((("references", k, *loc), f"{check.reference}: {msg}"))
    if case.numerics.dx not in case.convergence.default and case.convergence.default:
        problems.append((("numerics", "dx"), "the default dx must be one of convergence.default"))
    if math.isclose(case.c0, 0.0):
        problems.append((("fluid", "sound_speed"), "sound speed must be positive"))
    problems += check_functionals(case) + check_comparisons(case) + _input_uncertainty_problems(case)
    problems += _ensemble_problems(case)
    problems += _manufactured_problems(case)
    return problems


def _manufactured_problems(case: Case) -> list[tuple[tuple[Any, ...], str]]:
    """A manufactured solution's channel is the domain box: periodic in x alone, from y = 0, walls (plates)
    at its bottom and top, no gravity or body force, and no ``initial`` fields (the solution gives them)."""
    m = case.manufactured
    if m is None:
        return []
    where = ("manufactured", "solution")
    problems: list[tuple[tuple[Any, ...], str]] = []
    if case.space is None or case.space.box is None or case.space.periodic != ["x"]:
        problems.append((where, f"{m.solution} needs domain.box periodic in x alone (the channel's period)"))
        return problems
    x0, _, y0, y1 = case.space.box
    if x0 != 0.0 or y0 != 0.0:
        problems.append((("domain", "box"), f"{m.solution}: the channel starts at x = 0 and y = 0"))
    walls = sorted(round(p.y, 12) for p in case.plates)
    if walls != [0.0, round(y1, 12)]:
        problems.append((("geometry",), f"{m.solution} needs one plate at y = 0 and one at y = {y1:g} m"))
    if case.gravity != 0.0 or any(case.body_force):
        problems.append((where, f"{m.solution} has no gravity or body force (gravity 0, body_force [0, 0])"))
    init = case.initial
    if any(getattr(init, f) is not None for f in ("vx", "vy", "pressure")) or init.eta:
        problems.append((("initial",), f"{m.solution} gives the initial fields itself: no initial: block"))
    if case.numerics.boundary != "adami" or case.numerics.wall_slip != WALL_SLIP[m.solution]:
        problems.append(
            (("numerics", "wall_slip"), f"{m.solution} verifies Adami {WALL_SLIP[m.solution]} walls")
        )
    return problems


def _check_space(case: Case, spacings: list[float]) -> list[tuple[tuple[Any, ...], str]]:
    """The periodic box: whole cells of every ladder dx along a periodic axis, no tank walls across it."""
    problems: list[tuple[tuple[Any, ...], str]] = []
    if case.space is None or case.space.box is None:
        return problems
    x0, x1, y0, y1 = case.space.box
    for axis, length in (("x", x1 - x0), ("y", y1 - y0)):
        if not case.periodic(axis):
            continue
        for spacing in sorted(set(spacings)):
            cells = length / spacing
            if abs(cells - round(cells)) > 1e-6 * max(1.0, cells):
                problems.append(
                    (
                        ("domain", "box"),
                        f"the period {length} m along {axis} is not a whole number of dx = {spacing} m cells "
                        "(the lattice would not tile across the seam)",
                    )
                )
        if case.tanks:
            problems.append(
                (
                    ("domain", "periodic"),
                    f"periodic in {axis} with a tank: its side walls would cut the period "
                    "(use plates for walls along a periodic direction)",
                )
            )
        if axis == "y" and case.plates:
            problems.append(
                (("domain", "periodic"), "periodic in y with a plate: the plate would cut the period")
            )
    for k, p in enumerate(case.geometry):
        spans = isinstance(p, Plate) and abs(p.x_range[0] - x0) <= 1e-9 and abs(p.x_range[1] - x1) <= 1e-9
        if isinstance(p, Plate) and case.periodic("x") and not spans:
            problems.append(
                (
                    (("geometry", k, "x_range")),
                    f"plate {p.name!r} must span the period box in x, [{x0}, {x1}]",
                )
            )
    return problems


def _check_shifting(case: Case) -> list[tuple[tuple[Any, ...], str]]:
    """Particle shifting has no free-surface limiter (``reference_solver.shifting``): refused unless the fluid
    fills the domain box and every side of the box that is not periodic is a plate spanning it, so that the
    fluid has no free surface."""
    if case.numerics.shifting.kind == "none":
        return []
    loc = ("numerics", "shifting", "kind")
    why = "particle shifting has no free-surface limiter: "
    if case.space is None or case.space.box is None or case.tanks or case.parts(MovingBody):
        return [(loc, why + "it needs a domain box filled with fluid (no tanks, no moving bodies)")]
    x0, x1, y0, y1 = case.space.box
    area = sum(b.size[0] * b.size[1] for b in case.fluid_blocks)
    if abs(area - (x1 - x0) * (y1 - y0)) > 1e-9 * (x1 - x0) * (y1 - y0) or case.initial.eta:
        return [(loc, why + "the fluid blocks must fill the domain box (a flat, complete fill)")]
    closed = {"x": case.periodic("x"), "y": case.periodic("y")}
    if not closed["x"]:
        return [(loc, why + "the box's sides in x must be periodic (plates only close it in y)")]
    if not closed["y"]:
        sides = {(p.side, p.y) for p in case.plates}
        if not (("below", y0) in sides and ("above", y1) in sides):
            return [(loc, why + f"the box needs plates below y = {y0} and above y = {y1}, or periodic y")]
    return []


def _check_ladder_h(case: Case, spacings: list[float]) -> list[tuple[tuple[Any, ...], str]]:
    """h / dx along the ladders within the schema's bounds (0.5, 4]."""
    problems: list[tuple[tuple[Any, ...], str]] = []
    for spacing in sorted(set(spacings)):
        ratio = case.convergence.h_over_dx_at(spacing, case.numerics)
        if not 0.5 < ratio <= 4.0:
            problems.append(
                (
                    ("convergence", "h_rule"),
                    f"the h rule gives h/dx = {ratio:.3g} at dx = {spacing} m (must lie in (0.5, 4])",
                )
            )
    return problems


def _constants(case: Case) -> tuple[dict[str, float], list[tuple[tuple[Any, ...], str]]]:
    try:
        return case_constants(case), []
    except ExpressionError as exc:
        name = next((n for n in case.constants if exc.message.startswith(f"constant {n!r}")), None)
        loc = ("constants", name) if name is not None else ("constants",)
        return {}, [(loc, str(exc))]


def _check_initial(case: Case, constants: dict[str, float]) -> list[tuple[tuple[Any, ...], str]]:
    """Each initial field compiles with the case's constants and its own variables; eta names fluid blocks."""
    problems: list[tuple[tuple[Any, ...], str]] = []
    init = case.initial
    for field in ("vx", "vy", "pressure"):
        text = getattr(init, field)
        if text is None:
            continue
        try:
            compile_expression(text, constants, InitialFields.VARIABLES[field])
        except ExpressionError as exc:
            problems.append((("initial", field), str(exc)))
    blocks = {b.name: b for b in case.fluid_blocks}
    for name, text in init.eta.items():
        if name not in blocks:
            problems.append((("initial", "eta", name), f"{name!r} is not a fluid block of this case"))
            continue
        try:
            eta = compile_expression(text, constants, InitialFields.VARIABLES["eta"])
        except ExpressionError as exc:
            problems.append((("initial", "eta", name), str(exc)))
            continue
        block = blocks[name]
        xs = np.linspace(block.origin[0], block.origin[0] + block.size[0], 401)
        try:
            top = block.size[1] + eta(x=xs)
        except ExpressionError as exc:
            problems.append((("initial", "eta", name), str(exc)))
            continue
        if np.min(top) <= 0.0:
            problems.append(
                (
                    ("initial", "eta", name),
                    f"the surface dips below the bottom of block {name!r} (depth <= 0)",
                )
            )
        if case.tanks:
            wall_top = min(t.origin[1] + t.size[1] for t in case.tanks)
            if block.origin[1] + np.max(top) > wall_top:
                problems.append(
                    (("initial", "eta", name), f"the surface of block {name!r} rises above a tank wall")
                )
    return problems


# ----------------------------------------------------------------------------------------------- load


def case_sha256(path: str | Path) -> str:
    """SHA-256 of the case file's bytes (the case's identity for reuse of finished runs)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def parse_case(text: str, file: str | Path = "<string>") -> Case:
    """Validate YAML text as a case; raise :class:`CaseError` naming file, field path and line."""
    try:
        root, data = load_bounded(text)
    except YAMLRefused as exc:
        raise CaseError(file, [CaseIssue("", exc.message, exc.line)]) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        raise CaseError(file, [CaseIssue("", f"not valid YAML: {exc}", line)]) from None
    if not isinstance(data, dict):
        raise CaseError(file, [CaseIssue("", "a case file must be a YAML mapping", 1)])
    dups = _duplicate_keys(root)
    if dups:
        raise CaseError(file, dups)
    version_note = _version_issue(data, root, file)
    try:
        case = Case.model_validate(data)
    except ValidationError as exc:
        issues = [version_note] if version_note is not None else []
        for err in exc.errors():
            loc = _clean_loc(tuple(err["loc"]))
            msg = err["msg"].removeprefix("Value error, ")
            if err["type"] == "union_tag_invalid":
                loc, msg = _unknown_tag(loc, err.get("ctx", {}))
            issues.append(CaseIssue(_path_str(loc), msg, _line(root, loc)))
        raise CaseError(file, issues) from None
    problems = _check_consistency(case)
    if problems:
        issues = [CaseIssue(_path_str(loc), msg, _line(root, loc)) for loc, msg in problems]
        raise CaseError(file, ([version_note] if version_note is not None else []) + issues)
    return case


def _version_issue(data: dict[str, Any], root: yaml.Node | None, file: str | Path) -> CaseIssue | None:
    """Refuse a file of another schema version (CaseError); for a file without one, the note to add to
    its problems if it does not validate (what changed since version 1 and the fix), else None."""
    line = _line(root, ("schema_version",)) if "schema_version" in data else None
    version = file_version(data)
    if version is None or version < 1:
        issue = CaseIssue("schema_version", f"must be a whole number, this suite's is {SCHEMA_VERSION}", line)
        raise CaseError(file, [issue])
    if version > SCHEMA_VERSION:
        message = f"the file is of schema version {version}, newer than this suite's {SCHEMA_VERSION}: update"
        raise CaseError(file, [CaseIssue("schema_version", message, line)])
    if version < SCHEMA_VERSION and "schema_version" in data:
        raise CaseError(file, [CaseIssue("schema_version", version_message(version, missing=False), line)])
    if "schema_version" not in data:
        return CaseIssue("schema_version", version_message(1, missing=True), None)
    return None


def load_case(path: str | Path) -> Case:
    """Read and validate a case file (``yaml.safe_load``; nothing is evaluated)."""
    path = Path(path)
    try:
        text = read_bounded(path)
    except OSError as exc:
        raise CaseError(path, [CaseIssue("", f"cannot read the file: {exc.strerror}")]) from None
    except YAMLRefused as exc:
        raise CaseError(path, [CaseIssue("", exc.message, exc.line)]) from None
    return parse_case(text, path)


def resolve_case_path(name_or_path: str | Path) -> Path:
    """A case given by path, or by name from ``cases/`` (``dam_break`` -> ``cases/dam_break.yaml``)."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    candidate = CASES_DIR / f"{name_or_path}.yaml"
    if candidate.exists():
        return candidate
    known = sorted(q.stem for q in CASES_DIR.glob("*.yaml"))
    guess = close_match(p.stem, known)
    hint = f"; did you mean {guess!r}?" if guess is not None else ";"
    message = f"no such case file or case name{hint} known: {', '.join(known)}"
    raise CaseError(p, [CaseIssue("", message)])


def list_cases() -> list[Path]:
    """The case files shipped in ``cases/``, sorted by name."""
    return sorted(CASES_DIR.glob("*.yaml"))


def _ensemble_problems(case: Case) -> list[tuple[tuple[Any, ...], str]]:
    """An ensemble whose phase starts after the run or that names a check the case does not have."""
    ens = case.ensemble
    if ens is None:
        return []
    problems: list[tuple[tuple[Any, ...], str]] = []
    if not ens.after < case.t_end:
        problems.append((("ensemble", "after"), f"{ens.after:g} s is not before t_end = {case.t_end:g} s"))
    names = [c.name for c in case.references]
    for k, name in enumerate(ens.checks):
        if name not in names:
            problems.append((("ensemble", "checks", k), f"{name!r} is not a check of this case ({names})"))
    return problems


def _input_uncertainty_problems(case: Case) -> list[tuple[tuple[Any, ...], str]]:
    """Input uncertainties that name no moving body with a motion table, or share a name."""
    problems: list[tuple[tuple[Any, ...], str]] = []
    bodies = {b.name: b for b in case.moving_bodies}
    names = [u.name for u in case.input_uncertainties]
    for k, unc in enumerate(case.input_uncertainties):
        loc = ("input_uncertainties", k)
        if names.count(unc.name) > 1:
            problems.append(((*loc, "name"), f"duplicate input uncertainty name {unc.name!r}"))
        body = bodies.get(unc.body)
        if body is None:
            problems.append(((*loc, "body"), f"{unc.body!r} is not a moving body of this case"))
        elif not body.motion:
            problems.append(((*loc, "body"), f"moving body {unc.body!r} has no motion table to speed up"))
    return problems
