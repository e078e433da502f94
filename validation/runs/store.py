"""Running one case with one solver into a deterministic folder, and reusing finished runs.

A run lands in ``<root>/<case>/<solver>[/<variant>][/fault-<fault>]/dx<dx>/`` with ``results.nc``,
``snapshots.nc`` (particle solvers) and ``run.json``. ``run.json`` is written last and holds the run's inputs
key (case file hash, solver and its version, dx, t_end, numerics overrides, planted fault, a digest of the
code that turns a case into a run and the versions of the numerical packages); a later request
with the same key reuses the folder instead of running again (automan: a study is a task graph that skips
finished work). Every file is written atomically, so an interrupted run leaves either the previous complete
run or nothing.

A run with a planted defect (``fault``, see :mod:`reference_solver.faults`; ``sphval sensitivity``) has a
folder and a key of its own: a faulted run is never reused as a correct one, nor a correct one as faulted.

A run that fails (the adapter raised, or the solver stopped early on a health check) is recorded in
``run.json`` with ``status`` and ``reason``; a failed run is never reused.

A solver that takes checkpoints (the reference solver) writes one now and then while it runs, with
``checkpoint_every`` seconds of wall time between two (:mod:`validation.runs.checkpoint`; ``checkpoint.npz``
in the run's folder unless ``checkpoint_dir`` says otherwise), and ``resume`` continues the run from it: a
resumed run gives the same bits as one never stopped. A checkpoint of another run's inputs key is refused;
a finished run removes its checkpoint.
An external solver's run is keyed by what the solver was given (:func:`external_run_key`: the digest of
the neutral case's bytes, the solver's version with its declaration and driver, dx, end time, overrides),
not by the suite's code digest: a change of the suite that leaves the neutral case as it was keeps the run.
The run records the digest of the code that measured its frames (``measured_by``, :func:`measure_digest`);
when that code changed, the frames the solver left are measured again and the solver is not rerun.

An external solver (a declared command, :mod:`validation.solvers.external`) runs through
:func:`validation.runs.external.run_external` in a child process; a crash or a timeout fails the run with the
reason, and output that cannot be read or fails the results check is ``refused``; neither lands anything.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib.metadata
import json
import tempfile
import time
import traceback
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from reference_solver.run_state import Checkpoints, StateMismatch
from validation.case import Case, case_sha256, load_case
from validation.results.atomic import write_json
from validation.results.format import write_dataset
from validation.results.provenance import REPO_ROOT
from validation.results.stop import StopReason
from validation.runs.checkpoint import (
    CHECKPOINT_FILE,
    CheckpointRefused,
    read_checkpoint,
    remove_checkpoint,
    write_checkpoint,
)
from validation.runs.external import (
    ExternalOutputRefused,
    NeutralInput,
    input_folder,
    prepare_input,
    remeasure_external,
    run_external,
)
from validation.runs.interrupt import interrupted
from validation.schema.perturbations import apply_case_overrides
from validation.solvers import ExternalSolver, SolverUnavailable, get_adapter
from validation.solvers.base import Progress

DEFAULT_RUNS_ROOT = Path("reports") / "runs"

Resume = Literal["never", "required", "when_valid"]
"""What :func:`run_case` does with a checkpoint of the run: ignore it (the run starts at t = 0 and writes its
own); resume from it, and refuse the run (:class:`~validation.runs.checkpoint.CheckpointRefused`) when there
is none or it is another run's (``sphval run --resume``); resume from it when there is one of this run, else
start at t = 0 and say why in the record (a nightly task)."""

#: The code, besides each solver's own package (its ``version()``), that shapes a run's results: the case
#: schema and loader, the solver adapters and models, the results format and the theory a model uses.
#: Its digest is part of every run's key, so that a run is reused only by the code that made it: a run
#: reused across a change of this code would make a report that a fresh checkout, rerunning it, does not
#: reproduce (``tests/runs/test_runs.py`` checks that the list covers what the adapters import).
RUN_CODE: tuple[str, ...] = (
    "validation/case.py",
    "validation/schema",
    "validation/solvers",
    "validation/results",
    "validation/theory/manufactured.py",
    "validation/theory/sluice_gate.py",
)

#: Numerical packages whose versions are part of a run's key (their round-off shapes the results).
RUN_PACKAGES: tuple[str, ...] = ("numpy", "scipy", "numba", "fipy")


@functools.cache
def code_digest(root: Path = REPO_ROOT) -> str:
    """SHA-256 (first 16 hex digits) over the paths and contents of the ``*.py`` files of :data:`RUN_CODE`."""
    digest = hashlib.sha256()
    for entry in RUN_CODE:
        path = root / entry
        files = sorted(path.rglob("*.py")) if path.is_dir() else [path]
        for f in files:
            digest.update(f.relative_to(root).as_posix().encode())
            digest.update(f.read_bytes())
    return digest.hexdigest()[:16]


def measure_digest() -> str:
    """What measures an external solver's frames: :func:`code_digest`, the reference solver's version (its
    probe sampler) and :func:`package_versions`, as one SHA-256 (first 16 hex digits)."""
    text = json.dumps(
        [code_digest(), get_adapter("reference_sph").version(), package_versions()], sort_keys=True
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def package_versions() -> dict[str, str]:
    """The installed versions of :data:`RUN_PACKAGES` (``absent`` where one is not installed)."""
    out = {}
    for name in RUN_PACKAGES:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "absent"
    return out


def dx_label(dx: float) -> str:
    """Folder label of a spacing: ``0.02 -> 'dx0.02'``, ``0.005 -> 'dx0.005'``."""
    return f"dx{dx:.6g}"


def run_dir(
    root: Path, case: str, solver: str, dx: float, variant: str = "default", *, fault: str = "none"
) -> Path:
    """The deterministic folder of one run (a planted defect ``fault`` other than ``"none"`` has its own)."""
    base = Path(root) / case / solver
    if variant != "default":
        base = base / variant
    if fault != "none":
        base = base / f"fault-{fault}"
    return base / dx_label(dx)


@dataclass
class RunRecord:
    """The outcome of one requested run."""

    case: str
    solver: str
    dx: float
    variant: str
    folder: str
    # "ok" | "stopped" (solver stopped early; results kept) | "failed" | "unavailable" | "refused" (an
    # external solver's output could not be read or failed the results check; nothing landed)
    status: str
    reason: str = ""
    reused: bool = False
    wall_time_s: float = 0.0
    key: dict[str, Any] = field(default_factory=dict)
    fault: str = "none"
    source: dict[str, Any] = field(default_factory=dict)
    """Where an imported run came from (``sphval import``: format, source path and hash, solver version);
    empty for a run the suite made."""
    solver_class: str = ""
    """The class of an imported run's solver (``sph``, ``swe``; :data:`validation.solvers.SOLVER_CLASSES`)."""
    restart: str = ""
    """Where the run resumed from (checkpoint, time, step), or why a checkpoint was refused; empty for a run
    from t = 0 that found none."""
    measured_by: str = ""
    """An external solver's run: :func:`measure_digest` of the code that measured its frames."""

    @property
    def results_path(self) -> Path:
        return Path(self.folder) / "results.nc"

    @property
    def snapshots_path(self) -> Path:
        return Path(self.folder) / "snapshots.nc"

    @property
    def has_results(self) -> bool:
        return self.status in ("ok", "stopped") and self.results_path.exists()


def read_record(folder: Path) -> RunRecord | None:
    """The record in ``folder/run.json``, or None when there is none (or it is unreadable)."""
    path = Path(folder) / "run.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        return RunRecord(**data)
    except (OSError, ValueError, TypeError):
        return None


def run_key(
    case_sha256: str,
    solver: str,
    dx: float,
    t_end: float,
    overrides: dict[str, Any],
    fault: str = "none",
) -> dict[str, Any]:
    """The inputs that identify a run: a finished run with the same key is reused.

    A planted defect is part of the key; the correct solver's key has no ``fault`` entry, so it can never
    equal a faulted run's. ``code`` (:func:`code_digest`) and ``packages`` (:func:`package_versions`) tie
    the run to the code and the numerical libraries that made it.
    """
    key = {
        "case_sha256": case_sha256,
        "solver": solver,
        "solver_version": get_adapter(solver).version(),
        "code": code_digest(),
        "packages": package_versions(),
        "dx": float(dx),
        "t_end": float(t_end),
        "overrides": dict(overrides),
    }
    if fault != "none":
        key["fault"] = fault
    return key


def external_run_key(
    case_sha256: str,
    solver: str,
    dx: float,
    t_end: float,
    overrides: dict[str, Any],
    given: str,
) -> dict[str, Any]:
    """The key of an external solver's run: what the solver was given (``given``, the digest of the neutral
    case's bytes: :func:`validation.runs.external.input_digest`) and its version (what it reports, with a
    digest of its declaration and its driver's ``sources``); no digest of the suite's code."""
    return {
        "case_sha256": case_sha256,
        "solver": solver,
        "solver_version": get_adapter(solver).version(),
        "input": given,
        "dx": float(dx),
        "t_end": float(t_end),
        "overrides": dict(overrides),
    }


def reusable_record(folder: Path, key: dict[str, Any]) -> RunRecord | None:
    """The finished run in ``folder`` when its inputs key is ``key`` (marked reused), else None."""
    previous = read_record(folder)
    if (
        previous is not None
        and previous.key == key
        and previous.status in ("ok", "stopped")
        and previous.results_path.exists()
    ):
        previous.reused = True
        return previous
    return None


def finished_run(
    case_path: str | Path,
    solver: str,
    *,
    dx: float,
    variant: str = "default",
    overrides: dict[str, Any] | None = None,
    root: str | Path = DEFAULT_RUNS_ROOT,
    t_end: float | None = None,
    fault: str = "none",
    case: Case | None = None,
) -> RunRecord | None:
    """The record of a finished run that :func:`run_case` would reuse, or None (nothing is run).

    ``case`` is the case file's loaded case, when the caller has it (the file is not loaded again)."""
    case = case if case is not None else load_case(case_path)
    t_end = float(t_end if t_end is not None else case.t_end)
    folder = run_dir(Path(root), case.name, solver, float(dx), variant, fault=fault)
    adapter = get_adapter(solver)
    if not isinstance(adapter, ExternalSolver):
        return reusable_record(
            folder, run_key(case_sha256(case_path), solver, dx, t_end, overrides or {}, fault)
        )
    if not adapter.available()[0] or not adapter.applies_to(case)[0]:
        return None
    case, solver_overrides = apply_case_overrides(case, dict(overrides or {}))
    with tempfile.TemporaryDirectory(prefix="sphval-input-") as tmp:
        given = prepare_input(
            adapter,
            case,
            case_file=Path(case_path),
            folder=Path(tmp) / "input",
            dx=float(dx),
            t_end=t_end,
            overrides=solver_overrides,
        ).digest
    key = external_run_key(case_sha256(case_path), solver, dx, t_end, overrides or {}, given)
    previous = reusable_record(folder, key)
    return previous if previous is not None and previous.measured_by == measure_digest() else None


def run_case(
    case_path: str | Path,
    solver: str,
    *,
    dx: float | None = None,
    t_end: float | None = None,
    variant: str = "default",
    overrides: dict[str, Any] | None = None,
    root: str | Path = DEFAULT_RUNS_ROOT,
    out_dir: str | Path | None = None,
    force: bool = False,
    progress: Progress | None = None,
    case: Case | None = None,
    fault: str = "none",
    checkpoint_every: float | None = None,
    resume: Resume = "never",
    checkpoint_dir: str | Path | None = None,
) -> RunRecord:
    """Run (or reuse) one case with one solver; never raises for a solver failure.

    The case file is validated first (:class:`validation.case.CaseError` propagates: bad input is the
    caller's to report). A solver error or early stop is returned as a record with its reason. ``fault``
    plants a named defect (:data:`reference_solver.faults.FAULTS`) in a solver whose adapter takes one;
    asking it of another solver is a ``ValueError``.

    ``checkpoint_every`` [s of wall time] makes a solver that takes checkpoints write one that often (None:
    never), into ``checkpoint_dir`` (default: the run's folder); ``resume`` (:data:`Resume`) says whether to
    continue from it. With ``resume="required"`` a missing or refused checkpoint raises
    :class:`~validation.runs.checkpoint.CheckpointRefused` before anything runs.
    """
    case_path = Path(case_path)
    case = case if case is not None else load_case(case_path)
    sha = case_sha256(case_path)
    dx = float(dx if dx is not None else case.numerics.dx)
    t_end = float(t_end if t_end is not None else case.t_end)
    overrides = dict(overrides or {})
    # The run key hashes every override; the solver sees the case with the case-level ones applied (a
    # variant's fluid.eos, a perturbed input: validation.schema.perturbations) and the numerics ones.
    case, solver_overrides = apply_case_overrides(case, overrides)
    adapter = get_adapter(solver)
    fault_kw = {}
    if fault != "none":
        from reference_solver.faults import FAULTS

        if fault not in FAULTS:
            raise ValueError(f"unknown fault {fault!r}; expected one of {sorted(FAULTS)}")
        if not adapter.takes_faults:
            raise ValueError(f"solver {solver!r} takes no planted fault (asked for {fault!r})")
        fault_kw["fault"] = fault
    folder = Path(out_dir) if out_dir else run_dir(Path(root), case.name, solver, dx, variant, fault=fault)
    external = isinstance(adapter, ExternalSolver)
    key = {} if external else run_key(sha, solver, dx, t_end, overrides, fault)
    record = RunRecord(case.name, solver, dx, variant, str(folder), "failed", key=key, fault=fault)

    ok, why = adapter.available()
    if ok:
        ok, why = adapter.applies_to(case)
    if not ok:
        record.status, record.reason = "unavailable", why
        return record

    prepared: NeutralInput | None = None
    if external:
        try:
            prepared = prepare_input(
                adapter,
                case,
                case_file=case_path,
                folder=input_folder(folder),
                dx=dx,
                t_end=t_end,
                overrides=solver_overrides,
            )
        except Exception as exc:  # the neutral case could not be built: a failed run with the reason
            record.reason = f"the neutral case could not be written: {type(exc).__name__}: {exc}"
            return record
        record.key = key = external_run_key(sha, solver, dx, t_end, overrides, prepared.digest)
        record.measured_by = measure_digest()
    previous = reusable_record(folder, key)
    if not force and previous is not None:
        if not external or previous.measured_by == record.measured_by:
            return previous
        remeasured = _remeasured(adapter, case, record, previous, prepared, t_end)
        if remeasured is not None:
            return remeasured

    checkpoint = Path(checkpoint_dir or folder) / CHECKPOINT_FILE
    restart_kw, record.restart = _restart(adapter, checkpoint, key, checkpoint_every, resume)
    start = time.perf_counter()
    try:
        if external:
            out = run_external(
                adapter,
                case,
                case_file=case_path,
                folder=folder,
                dx=dx,
                t_end=t_end,
                overrides=solver_overrides,
                case_sha256=sha,
                progress=progress,
                prepared=prepared,
            )
        else:
            out = adapter.run(
                case,
                dx=dx,
                t_end=t_end,
                overrides=solver_overrides,
                case_sha256=sha,
                progress=progress,
                **fault_kw,
                **restart_kw,
            )
    except SolverUnavailable as exc:
        record.status, record.reason = "unavailable", str(exc)
        return record
    except StateMismatch as exc:  # a checkpoint with this run's key whose arrays do not fit it
        if resume == "required":
            raise CheckpointRefused(f"{checkpoint}: {exc}; refused, not used") from exc
        remove_checkpoint(checkpoint)  # a retry starts from t = 0
        record.reason = f"{checkpoint}: {exc}; refused and removed"
        return record
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # a crashing solver is a finding for the report, not a crash of the suite
        if interrupted():  # the interrupt was swallowed where it arrived (numba's compiler): not a failure
            raise KeyboardInterrupt from exc
        if isinstance(exc, ExternalOutputRefused):
            record.status = "refused"
        record.reason = f"{type(exc).__name__}: {exc}"
        record.wall_time_s = time.perf_counter() - start
        tb = traceback.format_exc(limit=8)
        write_json({**asdict(record), "traceback": tb}, folder / "error.json", sort_keys=True)
        _remove(folder / "run.json")
        return record
    record.wall_time_s = time.perf_counter() - start
    landed = _land(record, out, folder)
    if adapter.takes_checkpoints:
        remove_checkpoint(checkpoint)  # a finished run removes its checkpoint
    return landed


def _land(record: RunRecord, out: Any, folder: Path) -> RunRecord:
    stop = StopReason.of(out.results.attrs)
    record.status = "ok" if stop.completed else "stopped"
    record.reason = stop.reason
    _remove(folder / "run.json")  # the old record must not vouch for new files while they are written
    write_dataset(out.results, folder / "results.nc")
    if out.snapshots is not None:
        write_dataset(out.snapshots, folder / "snapshots.nc")
    _remove(folder / "error.json")
    write_json(asdict(record) | {"reused": False}, folder / "run.json", sort_keys=True)
    return record


def _restart(
    adapter: Any, checkpoint: Path, key: dict[str, Any], every_s: float | None, resume: Resume
) -> tuple[dict[str, Any], str]:
    """The adapter's ``checkpoints`` / ``resume`` arguments for a run, and the record's ``restart`` line.

    Raises :class:`CheckpointRefused` when ``resume`` is ``"required"`` and there is no usable checkpoint.
    """
    if not adapter.takes_checkpoints:
        if resume == "required":
            raise CheckpointRefused(f"{adapter.name} writes no checkpoints: there is nothing to resume")
        return {}, ""
    kw: dict[str, Any] = {}
    if every_s is not None:
        kw["checkpoints"] = Checkpoints(float(every_s), lambda state: _save(checkpoint, state, key))
    if resume == "never":
        return kw, ""
    try:
        state = read_checkpoint(checkpoint, key)
    except FileNotFoundError:
        if resume == "required":
            raise CheckpointRefused(
                f"{checkpoint}: no checkpoint to resume from (a run writes one every --checkpoint-every "
                "seconds; run without --resume to start from t = 0)"
            ) from None
        return kw, ""
    except CheckpointRefused as exc:
        if resume == "required":
            raise CheckpointRefused(f"{exc}; run without --resume to start from t = 0") from exc
        return kw, f"{exc}; started from t = 0"
    kw["resume"] = state
    return kw, f"resumed from {checkpoint} at t = {float(state['t']):.6g} s, step {int(state['step'])}"


def _save(checkpoint: Path, state: dict[str, Any], key: dict[str, Any]) -> None:
    """Write a checkpoint; a write that fails (a full disk) is a warning, and the run goes on."""
    try:
        write_checkpoint(checkpoint, state, key)
    except OSError as exc:
        warnings.warn(f"checkpoint not written to {checkpoint}: {exc}", RuntimeWarning, stacklevel=2)


def _remeasured(
    adapter: ExternalSolver,
    case: Case,
    record: RunRecord,
    previous: RunRecord,
    prepared: NeutralInput | None,
    t_end: float,
) -> RunRecord | None:
    """A finished external run whose measuring code changed, measured again from the frames its solver
    left (the solver is not rerun); None when they cannot be (gone, refused): the run is made again."""
    if prepared is None:
        return None
    folder = Path(record.folder)
    try:
        out = remeasure_external(adapter, case, folder=folder, prepared=prepared, dx=record.dx, t_end=t_end)
    except (ExternalOutputRefused, OSError, ValueError):
        return None
    record.wall_time_s = previous.wall_time_s
    landed = _land(record, out, folder)
    landed.reused = True
    return landed


def _remove(path: Path) -> None:
    with contextlib.suppress(FileNotFoundError):
        path.unlink()
