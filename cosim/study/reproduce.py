"""A resumable pipeline of stages, each cached in one HDF5 file keyed by a hash of its inputs.

    pipe = Pipeline("runs/paper")
    pipe.add(Stage("cfd_forced", forced_cfd_stage, {"mach": 0.82, ...}))
    pipe.add(Stage("rom", train_rom_stage, {"n_monte_carlo": 10}, depends=("cfd_forced",)))
    pipe.run()                       # a second call skips both: their files exist

Cache key of a stage (`stage_key`): SHA-256 of the JSON of its name, its parameters, the keys of
the stages it depends on and `STAGE_FORMAT`. So a changed parameter anywhere upstream gives new
keys downstream and those stages run again; unchanged stages are skipped.

Files under the pipeline's root:

    stages/<name>-<key12>.h5          the finished output (root attributes: stage, key,
                                      parameters JSON, wall_time_s, provenance)
    stages/<name>-<key12>.h5.part     the output while the stage runs (renamed when done)
    checkpoints/<name>-<key12>.h5     a long stage's checkpoint (it resumes from it)
    stages/<name>-<key12>.lock        held (host:pid) while a process runs the stage, so two
                                      pipelines on one folder never run a stage twice
    manifest.json                     stage -> file, key, status, wall time (for people)

A stage function `func(ctx, **params)` writes its results into `ctx.output` (an open h5py
File) and may checkpoint to `ctx.checkpoint` (a path). A crash or Ctrl-C while a stage runs
leaves its `.part` file (discarded) and its checkpoint (kept): the rerun resumes from the last
checkpoint, so at most the work since it is lost.

Stages whose dependencies are finished run concurrently when `run` is given an executor
(`cosim.study.campaign`: a Dask cluster); without one they run in this process, in order.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import time
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from solver.errors import ConfigError

#: bump when the layout of stage outputs changes: every key changes, every stage reruns
STAGE_FORMAT = 1


def _jsonable(value: Any) -> Any:
    """Parameters as plain JSON types (arrays as lists, tuples as lists, paths as str)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise ConfigError(
        f"stage parameter {value!r} of type {type(value).__name__} cannot be hashed: use "
        "numbers, strings, lists, dicts or numpy arrays"
    )


def stage_key(name: str, params: Mapping[str, Any], upstream: Mapping[str, str]) -> str:
    """SHA-256 (hex) of the stage name, its parameters and its dependencies' keys."""
    blob = json.dumps(
        {
            "format": STAGE_FORMAT,
            "stage": name,
            "params": _jsonable(params),
            "upstream": dict(sorted(upstream.items())),
        },
        sort_keys=True,
        allow_nan=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()


@dataclass(frozen=True)
class Stage:
    """One step of a pipeline.

    Attributes
    ----------
    name
        Unique name (letters, digits, '_', '.').
    func
        ``func(ctx: StageContext, **params) -> None``: a module-level function (it may run in
        a Dask worker) that writes into ``ctx.output``.
    params
        Its keyword arguments: JSON types or numpy arrays; all of them enter the cache key.
    depends
        Names of stages whose outputs it reads (``ctx.inputs[name]``, the finished file).
    """

    name: str
    func: Callable[..., None]
    params: Mapping[str, Any] = field(default_factory=dict)
    depends: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        allowed = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.")
        if not self.name or set(self.name) - allowed:
            raise ConfigError(
                f"stage name {self.name!r} is not allowed: use letters, digits, '_' and '.'"
            )


@dataclass(frozen=True)
class StageContext:
    """What a running stage gets besides its parameters."""

    name: str
    key: str
    output: Any  # an h5py.File open for writing (the .part file)
    checkpoint: Path
    inputs: Mapping[str, Path]
    output_path: Path

    def artifact(self, suffix: str) -> Path:
        """A file beside the output for what is not an HDF5 group (a model, an FMU):
        stages/<name>-<key12>.<suffix>, written before the output is complete."""
        return self.output_path.with_name(f"{self.output_path.stem}.{suffix}")


@dataclass(frozen=True)
class StageReport:
    """Outcome of one stage in `Pipeline.run`: status "cached", "done", "failed", "busy"
    (another process runs it) or "skipped" (a dependency is busy elsewhere)."""

    name: str
    status: str
    path: Path
    wall_time: float
    message: str = ""


def execute_stage(
    name: str,
    key: str,
    func: Callable[..., None],
    params: Mapping[str, Any],
    output: Path,
    checkpoint: Path,
    inputs: Mapping[str, Path],
) -> float:
    """Run one stage into ``output`` (through ``output.part``, renamed at the end).

    Root attributes of the output: ``stage``, ``key``, ``parameters`` (JSON), ``wall_time_s``
    and the provenance of `solver.provenance`. The checkpoint is removed once the output is in
    place. Returns the wall time in s. A module-level function so a Dask worker can run it.
    """
    import h5py

    from solver.provenance import write_provenance

    output.parent.mkdir(parents=True, exist_ok=True)
    checkpoint.parent.mkdir(parents=True, exist_ok=True)
    part = output.with_name(output.name + ".part")
    start = time.perf_counter()
    try:
        with h5py.File(part, "w") as f:
            ctx = StageContext(name, key, f, checkpoint, dict(inputs), output)
            func(ctx, **params)
            wall = time.perf_counter() - start
            write_provenance(f, {"stage": name, "parameters": _jsonable(params)})
            f.attrs["stage"] = name
            f.attrs["key"] = key
            f.attrs["parameters"] = json.dumps(_jsonable(params), sort_keys=True)
            f.attrs["wall_time_s"] = wall
    except BaseException:
        part.unlink(missing_ok=True)
        raise
    part.replace(output)
    for leftover in checkpoint.parent.glob(checkpoint.name + "*"):
        leftover.unlink()
    return wall


def _alive(pid: int) -> bool:
    """Whether a process with this id runs on this host."""
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Pipeline:
    """Stages in dependency order under one root folder (see the module docstring)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.stages: dict[str, Stage] = {}
        self._keys: dict[str, str] = {}

    def add(self, stage: Stage) -> Stage:
        """Append a stage; its dependencies must have been added before."""
        if stage.name in self.stages:
            raise ConfigError(f"stage {stage.name!r} is added twice")
        missing = [d for d in stage.depends if d not in self.stages]
        if missing:
            raise ConfigError(
                f"stage {stage.name!r} depends on {missing}, which are not added yet; add "
                f"them first (known: {list(self.stages)})"
            )
        self.stages[stage.name] = stage
        upstream = {d: self._keys[d] for d in stage.depends}
        self._keys[stage.name] = stage_key(stage.name, stage.params, upstream)
        return stage

    def key(self, name: str) -> str:
        return self._keys[self._known(name)]

    def output_path(self, name: str) -> Path:
        """Where the stage's finished output is (or will be)."""
        return self.root / "stages" / f"{name}-{self.key(name)[:12]}.h5"

    def checkpoint_path(self, name: str) -> Path:
        return self.root / "checkpoints" / f"{name}-{self.key(name)[:12]}.h5"

    def is_done(self, name: str) -> bool:
        return self.output_path(name).is_file()

    def _known(self, name: str) -> str:
        if name not in self.stages:
            raise ConfigError(f"stage {name!r} is not known: choose from {list(self.stages)}")
        return name

    def _closure(self, names: Iterable[str] | None) -> list[str]:
        """The stages asked for and everything they depend on, in pipeline order."""
        if names is None:
            return list(self.stages)
        wanted: set[str] = set()
        todo = [self._known(n) for n in names]
        while todo:
            n = todo.pop()
            if n not in wanted:
                wanted.add(n)
                todo.extend(self.stages[n].depends)
        return [n for n in self.stages if n in wanted]

    def _arguments(self, name: str) -> tuple:
        stage = self.stages[name]
        inputs = {d: self.output_path(d) for d in stage.depends}
        return (
            name,
            self.key(name),
            stage.func,
            dict(stage.params),
            self.output_path(name),
            self.checkpoint_path(name),
            inputs,
        )

    def run(
        self,
        names: Iterable[str] | None = None,
        *,
        executor: Executor | None = None,
        on_event: Callable[[StageReport], None] | None = None,
    ) -> list[StageReport]:
        """Run the stages not finished yet (and those ``names`` need; default all).

        With ``executor`` every stage whose dependencies are finished is submitted at once, so
        independent stages run concurrently. A failed stage stops its dependents; the others
        go on, and its exception is raised after all that can finish has finished.
        """
        order = self._closure(names)
        reports: dict[str, StageReport] = {}
        errors: list[BaseException] = []

        def record(report: StageReport) -> None:
            reports[report.name] = report
            self._write_manifest(reports)
            if on_event is not None:
                on_event(report)

        for n in order:
            if self.is_done(n):
                record(StageReport(n, "cached", self.output_path(n), 0.0))
        pending = [n for n in order if n not in reports]
        running: dict[Future, str] = {}

        def status(name: str) -> str:
            return reports[name].status if name in reports else ""

        while pending or running:
            ready = [
                n
                for n in pending
                if all(status(d) in ("cached", "done") for d in self.stages[n].depends)
            ]
            blocked = [
                n
                for n in pending
                if any(status(d) in ("failed", "busy", "skipped") for d in self.stages[n].depends)
            ]
            for n in blocked:
                pending.remove(n)
                why = [d for d in self.stages[n].depends if status(d) not in ("cached", "done")]
                kind = "failed" if any(status(d) == "failed" for d in why) else "skipped"
                record(StageReport(n, kind, self.output_path(n), 0.0, f"needs {', '.join(why)}"))
            for n in ready:
                pending.remove(n)
                if self.is_done(n):  # finished by another process meanwhile
                    record(StageReport(n, "cached", self.output_path(n), 0.0))
                    continue
                if not self._acquire(n):
                    record(StageReport(n, "busy", self.output_path(n), 0.0, "runs elsewhere"))
                    continue
                if executor is None:
                    try:
                        wall = execute_stage(*self._arguments(n))
                    except KeyboardInterrupt:
                        raise
                    except Exception as exc:
                        errors.append(exc)
                        record(StageReport(n, "failed", self.output_path(n), 0.0, repr(exc)))
                    else:
                        record(StageReport(n, "done", self.output_path(n), wall))
                    finally:
                        self._release(n)
                else:
                    running[executor.submit(execute_stage, *self._arguments(n))] = n
            if not running:
                if pending and not ready and not blocked:
                    raise ConfigError(f"stages {pending} can never run: check their dependencies")
                continue
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for future in finished:
                n = running.pop(future)
                self._release(n)
                try:
                    wall = future.result()
                except Exception as exc:
                    errors.append(exc)
                    record(StageReport(n, "failed", self.output_path(n), 0.0, repr(exc)))
                else:
                    record(StageReport(n, "done", self.output_path(n), wall))
        if errors:
            raise errors[0]
        return [reports[n] for n in order]

    def lock_path(self, name: str) -> Path:
        return self.output_path(name).with_suffix(".lock")

    def _acquire(self, name: str) -> bool:
        """Take the stage's lock file (host:pid inside); False while another live process on
        this host (or any process on another host) holds it. A stale lock (its process is
        gone) is taken over."""
        path = self.lock_path(name)
        path.parent.mkdir(parents=True, exist_ok=True)
        me = f"{socket.gethostname()}:{os.getpid()}"
        for _ in range(2):
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                host, _, pid = path.read_text().partition(":")
                if host != socket.gethostname() or _alive(int(pid or 0)):
                    return False
                path.unlink(missing_ok=True)  # stale: its process is gone
                continue
            with os.fdopen(fd, "w") as f:
                f.write(me)
            return True
        return False

    def _release(self, name: str) -> None:
        self.lock_path(name).unlink(missing_ok=True)

    def _write_manifest(self, reports: Mapping[str, StageReport]) -> None:
        self.root.mkdir(parents=True, exist_ok=True)
        manifest = {
            n: {
                "key": self.key(n),
                "file": str(self.output_path(n).relative_to(self.root)),
                "depends": list(self.stages[n].depends),
                "status": reports[n].status
                if n in reports
                else ("done" if self.is_done(n) else "not run"),
                "wall_time_s": reports[n].wall_time if n in reports else None,
                "message": reports[n].message if n in reports else "",
            }
            for n in self.stages
        }
        path = self.root / "manifest.json"
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(manifest, indent=1))
        tmp.replace(path)
