"""External solvers: a solver that is a command, declared in YAML, started from the suite's own particles.

A declaration (``solvers/<name>.yaml`` in the repository for the shipped ones; a user's folder through
``sphval --solvers-dir DIR`` or the ``SPHVAL_SOLVERS_DIR`` environment variable) names a command template, the
format of the output the command writes, and how to ask its version::

    name: toy_sph
    description: A tiny explicit SPH step in plain Python.
    command: ["{python}", "{solver_dir}/toy_sph/driver.py", "--case-dir", "{case_dir}", "--out", "{out}"]
    output: frames
    version: {command: ["{python}", "{solver_dir}/toy_sph/driver.py", "--version"]}
    sources: [toy_sph/driver.py]

Placeholders (:data:`PLACEHOLDERS`): ``{python}`` the suite's own interpreter, ``{repo}`` the repository,
``{solver_dir}`` the declaration's folder (fixed for a solver; the executable, the command's first word, may
use only these three), and per run ``{case_dir}`` the neutral case folder, ``{case}`` its copy of the case
file, ``{particles}`` the initial particles, ``{config}`` the run's numbers, ``{out}`` the folder the solver
writes to, ``{dx}``, ``{t_end}``, ``{threads}``. An unknown placeholder is refused when the declaration is
read.

The suite writes the case in a neutral form (:func:`write_neutral_case`): the case file, ``config.json`` (dx,
h, kernel, c0, the EOS, viscosity, gravity, body force, periodic axes, the box, the output and snapshot times)
and ``particles.vtu``, the initial particle set the reference solver itself starts from (``build_setup`` and
:class:`reference_solver.runner.System`: fluid, walls and bodies, in that order, with their kinds, masses,
densities, pressures and velocities), so that both solvers start from the same particles. The run itself
(a child process with a time limit) is :mod:`validation.runs.external`; what the command wrote is read back by
:mod:`validation.solvers.frames`.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import string
import subprocess
import sys
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from reference_solver.eos import EOS_IDS, pressure
from reference_solver.kernels import KERNEL_RADIUS
from reference_solver.layout import F_MASS, F_RHO, F_VX, F_VY, F_X, F_Y, T_BODY, T_ID, T_KIND
from reference_solver.runner import System
from validation.case import Case, Numerics
from validation.schema.safe_yaml import YAMLRefused, load_bounded, read_bounded
from validation.solvers.base import no_source_term
from validation.solvers.reference_sph import build_config, build_setup, eos_parameters, h_over_dx, run_domain

REPO_ROOT = Path(__file__).resolve().parents[2]
#: The shipped declarations.
SHIPPED_DIR = REPO_ROOT / "solvers"
#: Environment variable naming users' declaration folders (separated by ``os.pathsep``).
USER_DIRS_ENV = "SPHVAL_SOLVERS_DIR"

#: Placeholders fixed for a solver (the executable may use only these).
STATIC_PLACEHOLDERS = ("python", "repo", "solver_dir")
#: Every placeholder a command template may use.
PLACEHOLDERS = (
    *STATIC_PLACEHOLDERS,
    "case_dir",
    "case",
    "particles",
    "config",
    "out",
    "dx",
    "t_end",
    "threads",
)
#: The output formats an external solver may declare: a VTU series with a .pvd, or results.nc itself.
OUTPUT_FORMATS = ("frames", "netcdf")

PARTICLES_FILE = "particles.vtu"
CONFIG_FILE = "config.json"
CASE_FILE = "case.yaml"
#: A JSON file the solver may write beside its output: n_steps, wall_time_s, stop_reason, attrs.
RUN_INFO_FILE = "run_info.json"


class SolverDeclarationError(ValueError):
    """A solver declaration failed validation; ``str()`` lists each problem as ``file: field: message``."""

    def __init__(self, file: str | Path, problems: list[tuple[str, str]]) -> None:
        self.file = str(file)
        self.problems = problems
        super().__init__(
            "\n".join(f"{self.file}: {where or '<declaration>'}: {msg}" for where, msg in problems)
        )


def placeholders(template: str) -> list[str]:
    """The placeholder names in ``template`` (``{{`` and ``}}`` are literal braces).

    >>> placeholders("{python} -c 'print({{1}})' --dx {dx}")
    ['python', 'dx']
    """
    return [name for _, name, _, _ in string.Formatter().parse(template) if name is not None]


class VersionSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    command: list[str] | None = Field(
        None, description="A command whose first line of output is the version."
    )
    text: str | None = Field(None, description="The version itself, when no command can tell it.")

    @model_validator(mode="after")
    def _one(self) -> VersionSpec:
        if (self.command is None) == (self.text is None):
            raise ValueError("give exactly one of 'command' and 'text'")
        return self


class SolverDeclaration(BaseModel):
    """What a ``solvers/<name>.yaml`` file says about an external solver."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$", description="Solver name (snake_case), as cases name it.")
    description: str = Field(min_length=10, description="What the solver is, in a sentence.")
    command: list[str] = Field(min_length=1, description="Command template, one word per item.")
    output: Literal["frames", "netcdf"] = Field(description="Format of what the command writes into {out}.")
    version: VersionSpec = Field(description="How to ask the solver's version.")
    sources: list[str] = Field(
        default_factory=list,
        description="Files (relative to the declaration) whose contents are part of the version: the driver.",
    )
    timeout_s: float = Field(3600.0, gt=0.0, description="Wall-clock limit of one run [s].")
    threads: int = Field(1, ge=1, description="Threads a run may use ({threads}).")
    cases: list[str] | None = Field(None, description="The cases it can express (default: every case).")
    checks_of: str | None = Field(
        None,
        description=(
            "A solver whose checks this one takes, in the cases it declares (``cases``, ``not_applicable``), "
            "without the case files naming it: a peer takes the reference solver's checks."
        ),
    )
    not_applicable: dict[str, str] = Field(
        default_factory=dict, description="Case name -> why the solver cannot express it."
    )
    install_hint: str = Field("", description="How to install it (shown when the executable is missing).")

    @field_validator("command")
    @classmethod
    def _known_placeholders(cls, v: list[str]) -> list[str]:
        _check_template(v, PLACEHOLDERS)
        _check_template(v[:1], STATIC_PLACEHOLDERS, "the executable (first word)")
        return v

    @field_validator("version")
    @classmethod
    def _version_placeholders(cls, v: VersionSpec) -> VersionSpec:
        if v.command is not None:
            _check_template(v.command, STATIC_PLACEHOLDERS, "a version command")
        return v


def _check_template(words: list[str], allowed: tuple[str, ...], what: str = "a command") -> None:
    for word in words:
        try:
            names = placeholders(word)
        except ValueError as exc:
            raise ValueError(f"{word!r}: {exc}") from None
        for name in names:
            if name not in allowed:
                raise ValueError(
                    f"unknown placeholder {{{name}}} in {word!r}; {what} may use {', '.join(allowed)}"
                )


def _location(loc: tuple[Any, ...]) -> str:
    out = ""
    for item in loc:
        out += f"[{item}]" if isinstance(item, int) else ("." if out else "") + str(item)
    return out


def load_declaration(path: str | Path) -> ExternalSolver:
    """The external solver declared in ``path``.

    Raises :class:`SolverDeclarationError` naming the file and the field."""
    path = Path(path)
    try:
        _, data = load_bounded(read_bounded(path))
    except (OSError, YAMLRefused, ValueError) as exc:
        raise SolverDeclarationError(path, [("", str(exc))]) from None
    if not isinstance(data, dict):
        raise SolverDeclarationError(path, [("", "a declaration is a mapping of fields")])
    try:
        decl = SolverDeclaration.model_validate(data)
    except ValidationError as exc:
        problems = [(_location(e["loc"]), e["msg"].removeprefix("Value error, ")) for e in exc.errors()]
        raise SolverDeclarationError(path, problems) from None
    if decl.name != path.stem:
        raise SolverDeclarationError(
            path, [("name", f"{decl.name!r} must match the file name {path.stem!r}")]
        )
    missing = [s for s in decl.sources if not (path.parent / s).is_file()]
    if missing:
        raise SolverDeclarationError(path, [("sources", f"no such file: {', '.join(missing)}")])
    return ExternalSolver(decl, path)


def load_declarations(folder: str | Path) -> list[ExternalSolver]:
    """Every ``*.yaml`` declaration in ``folder``, by name (a missing folder is refused)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise SolverDeclarationError(folder, [("", "no such folder of solver declarations")])
    return [load_declaration(p) for p in sorted(folder.glob("*.yaml"))]


def user_dirs(environ: dict[str, str] | None = None) -> list[Path]:
    """The users' declaration folders named by ``SPHVAL_SOLVERS_DIR``."""
    value = (os.environ if environ is None else environ).get(USER_DIRS_ENV, "")
    return [Path(p) for p in value.split(os.pathsep) if p]


class ExternalSolver:
    """An external solver behind the adapter interface (``available``, ``version``, ``applies_to``).

    Its run is a child process (:func:`validation.runs.external.run_external`), not an in-process call."""

    #: A foreign solver takes no planted defect of the reference solver.
    takes_faults = False
    #: Nor does it write the reference solver's checkpoints.
    takes_checkpoints = False

    def __init__(self, declaration: SolverDeclaration, path: Path) -> None:
        self.declaration = declaration
        self.path = Path(path).resolve()
        self.name = declaration.name
        self._version: str | None = None

    @property
    def solver_dir(self) -> Path:
        return self.path.parent

    def static_values(self) -> dict[str, str]:
        return {"python": sys.executable, "repo": str(REPO_ROOT), "solver_dir": str(self.solver_dir)}

    def executable(self) -> str:
        """The command's first word with its placeholders filled."""
        return self.declaration.command[0].format(**self.static_values())

    def available(self) -> tuple[bool, str]:
        exe = self.executable()
        found = (os.path.isfile(exe) and os.access(exe, os.X_OK)) if os.sep in exe else shutil.which(exe)
        if not found:
            hint = f"; {self.declaration.install_hint}" if self.declaration.install_hint else ""
            # Named relative to the repository when it lies inside it: the reason lands in the committed
            # report, which must read the same from any checkout.
            inside = exe.startswith(str(REPO_ROOT) + os.sep)
            shown = os.path.relpath(exe, REPO_ROOT) if inside else exe
            return False, f"executable {shown} not found{hint}"
        return True, ""

    def source_digest(self) -> str:
        """A digest of the declaration and its ``sources``: a changed driver is a new version."""
        h = hashlib.sha256(self.path.read_bytes())
        for rel in self.declaration.sources:
            h.update(rel.encode())
            h.update((self.solver_dir / rel).read_bytes())
        return h.hexdigest()[:10]

    def version(self) -> str:
        """``<what the solver says>+decl<digest>`` (``absent`` when the executable is missing)."""
        if self._version is None:
            self._version = f"{self._reported_version()}+decl{self.source_digest()}"
        return self._version

    def _reported_version(self) -> str:
        spec = self.declaration.version
        if spec.text is not None:
            return spec.text
        if not self.available()[0]:
            return "absent"
        cmd = [w.format(**self.static_values()) for w in spec.command or []]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
        except (OSError, subprocess.TimeoutExpired) as exc:
            return f"unknown ({type(exc).__name__})"
        lines = proc.stdout.strip().splitlines()
        if proc.returncode != 0 or not lines:
            return f"unknown (version command exited {proc.returncode})"
        return re.sub(r"\s+", " ", lines[0]).strip()

    def applies_to(self, case: Case) -> tuple[bool, str]:
        decl = self.declaration
        if case.manufactured is not None:
            return False, no_source_term(self.name)
        if case.name in decl.not_applicable:
            return False, decl.not_applicable[case.name]
        if decl.cases is not None and case.name not in decl.cases:
            return False, f"{self.name} declares no driver for this case (its cases: {', '.join(decl.cases)})"
        return True, ""

    def takes_checks_of(self, solver: str, case_name: str) -> bool:
        """Whether this solver takes the checks that name ``solver`` in the case ``case_name``."""
        decl = self.declaration
        declared = case_name in decl.not_applicable or decl.cases is None or case_name in decl.cases
        return decl.checks_of == solver and declared

    def command(self, values: dict[str, Any]) -> list[str]:
        """The command of one run: every word of the template filled with ``values`` and the static ones."""
        filled = {**self.static_values(), **{k: str(v) for k, v in values.items()}}
        return [w.format(**filled) for w in self.declaration.command]


def neutral_particles(case: Case, dx: float, t_end: float, numerics: Numerics) -> dict[str, np.ndarray]:
    """The reference solver's particles at t = 0, per particle: x, y, vx, vy, rho, p, mass, kind, body, id.

    The fluid, the walls and the moving bodies in that order (``kind`` 0, 1, 2; ``body`` the body's index, -1
    otherwise), with the masses and (hydrostatic or given) densities of
    :class:`reference_solver.runner.System` and the pressure of the case's EOS at each density."""

    system = System(build_setup(case, dx, numerics), build_config(case, numerics, dx, t_end))
    f, t = system.fields, system.tags
    order = np.argsort(t[T_ID], kind="stable")
    eos_id = EOS_IDS[case.fluid.eos.kind]
    p1, p2 = eos_parameters(case)
    rho = f[F_RHO, order]
    p = np.array([pressure(eos_id, float(r), case.fluid.rho0, case.c0, p1, p2) for r in rho])
    return {
        "x": f[F_X, order],
        "y": f[F_Y, order],
        "vx": f[F_VX, order],
        "vy": f[F_VY, order],
        "rho": rho,
        "p": p,
        "mass": f[F_MASS, order],
        "kind": t[T_KIND, order].astype(np.int64),
        "body": t[T_BODY, order].astype(np.int64),
        "id": np.arange(order.size, dtype=np.int64),
    }


def run_numbers(case: Case, dx: float, t_end: float, numerics: Numerics, threads: int) -> dict[str, Any]:
    """``config.json``: the numbers of the run an external solver needs beside the case file."""

    eos = case.fluid.eos
    hdx = h_over_dx(case, numerics, dx)
    return {
        "case": case.name,
        "dimension": case.dimension,
        "dx": dx,
        "h": hdx * dx,
        "h_over_dx": hdx,
        "kernel": numerics.kernel,
        "support_radius": KERNEL_RADIUS[numerics.kernel] * hdx * dx,
        "t_end": t_end,
        "output_dt": case.probes.output_dt,
        "snapshot_times": [float(t) for t in case.probes.snapshot_schedule(t_end)],
        "rho0": case.fluid.rho0,
        "c0": case.c0,
        "eos": eos.model_dump(mode="json"),
        "viscosity": case.fluid.viscosity,
        "gravity": [0.0, -case.gravity],
        "body_force": list(case.body_force),
        "periodic": [case.periodic("x"), case.periodic("y")],
        "domain": list(run_domain(case, numerics, dx)),
        "alpha": numerics.alpha,
        "cfl": numerics.cfl,
        "threads": threads,
        "particles": PARTICLES_FILE,
        "kinds": {"fluid": 0, "wall": 1, "body": 2},
    }


def write_particles_vtu(path: Path, particles: dict[str, np.ndarray]) -> None:
    """Particles as a VTU of vertex cells: points (x, y, 0) and point data ``velocity`` (n, 3), rho, p,
    mass, kind, body, id (the names :mod:`validation.solvers.frames` reads back)."""
    import meshio

    n = particles["x"].size
    points = np.column_stack([particles["x"], particles["y"], np.zeros(n)])
    velocity = np.column_stack([particles["vx"], particles["vy"], np.zeros(n)])
    data = {"velocity": velocity, **{k: particles[k] for k in ("rho", "p", "mass", "kind", "body", "id")}}
    meshio.write(
        str(path),
        meshio.Mesh(points, [("vertex", np.arange(n).reshape(-1, 1))], point_data=data),
        binary=True,
    )


def write_neutral_case(
    case: Case,
    case_file: Path | None,
    folder: Path,
    *,
    dx: float,
    t_end: float,
    numerics: Numerics,
    threads: int = 1,
) -> dict[str, np.ndarray]:
    """Write ``case.yaml``, ``config.json`` and ``particles.vtu`` into ``folder``; return the particles."""
    folder.mkdir(parents=True, exist_ok=True)
    if case_file is not None:
        shutil.copyfile(case_file, folder / CASE_FILE)
    particles = neutral_particles(case, dx, t_end, numerics)
    write_particles_vtu(folder / PARTICLES_FILE, particles)
    numbers = run_numbers(case, dx, t_end, numerics, threads)
    (folder / CONFIG_FILE).write_text(json.dumps(numbers, indent=1, sort_keys=True), encoding="utf-8")
    return particles
