"""Output files a user can trust (DEVELOPERS.md: a user's file is sacred).

Every command that writes results follows the same four rules, all kept here:

1. `check_outputs`, before any computing: an output that is also an input of the command is
   refused, even with ``overwrite``; an existing output is refused unless ``overwrite``; the
   output's folder is created if missing and must take a new file (probed with a temporary
   one), so ``/proc/x``, a parent that is a file or a read-only folder fail at once.
2. `OutputLock`: an exclusive lock (the `filelock` package, ``flock`` on ``.NAME.lock`` beside
   each file, removed at the end) on every output and checkpoint for the run's lifetime; a
   second process writing the same file is refused, naming the file and the holder's PID.
3. `atomic_path`: every write goes to a temporary file in the same folder, renamed into place
   with `os.replace`, so a crash, ``kill -9``, a full disk or a reader holding the old file
   leaves the old file whole.
4. Every refusal or failed write is an `OutputError` (a `ConfigError`) naming the file and why.

`claim_outputs` applies rules 1 and 2 to the same files: the one call a run makes first.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

from solver.errors import ConfigError


class OutputError(ConfigError):
    """An output cannot or may not be written; the message names the file and why."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_FILE_MODE = 0o666 & ~_umask()


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def check_outputs(
    outputs: Iterable[str | Path | None],
    *,
    inputs: Iterable[str | Path | None] = (),
    overwrite: bool = False,
    replaceable: Iterable[str | Path | None] = (),
) -> None:
    """Refuse, before a run starts, the outputs it must not or cannot write (rule 1).

    Parameters
    ----------
    outputs
        The files the run will write (None entries are skipped).
    inputs
        The files it reads: an output that is one of them is refused even with ``overwrite``.
    overwrite
        Allow replacing existing outputs (the CLI's ``--overwrite``).
    replaceable
        Outputs that may exist without ``overwrite`` (a checkpoint the run resumes from and
        keeps writing, the partial result of the run it continues).
    """
    ins = [Path(p) for p in inputs if p is not None]
    allowed = [Path(p) for p in replaceable if p is not None]
    for out in (Path(p) for p in outputs if p is not None):
        for source in ins:
            if _same_file(out, source):
                raise OutputError(
                    f"output {str(out)!r} is also an input of this command ({str(source)!r}): "
                    "choose another output file (--overwrite does not allow this)"
                )
        if out.is_dir():
            raise OutputError(f"output {str(out)!r} is a folder: give a file name")
        if out.exists() and not overwrite and not any(_same_file(out, a) for a in allowed):
            raise OutputError(
                f"output {str(out)!r} exists: choose another file, remove it, or pass "
                "--overwrite (overwrite=True) to replace it"
            )
        _probe_folder(out)


def _probe_folder(out: Path) -> None:
    """Create the folder of ``out`` if missing and check that it takes a new file."""
    folder = out.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".probe", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        probe_failed = not exc.filename or str(exc.filename).endswith(".probe")
        where = folder if probe_failed else exc.filename
        raise OutputError(
            f"output {str(out)!r} cannot be written: {exc.strerror or exc} ({str(where)!r})"
        ) from None


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path in the folder of ``path`` to write to; renamed onto ``path``
    (`os.replace`) when the block ends without error, removed otherwise (rule 3).

    The temporary name keeps the suffix (``.NAME.XXXX.part.h5``) so writers that go by the
    extension (matplotlib) see the right format.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(
            prefix=f".{path.stem}.", suffix=f".part{path.suffix}", dir=path.parent
        )
        os.close(fd)
        os.chmod(name, _FILE_MODE)
    except OSError as exc:
        raise OutputError(f"cannot write {str(path)!r}: {exc.strerror or exc}") from None
    tmp = Path(name)
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(
            f"writing {str(path)!r} failed: {exc.strerror or exc}; the previous file, if any, "
            "is unchanged"
        ) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def lock_path(path: str | Path) -> Path:
    """The lock file of an output: ``.NAME.lock`` in the same folder."""
    path = Path(path)
    return path.with_name(f".{path.name}.lock")


class OutputLock:
    """Exclusive locks on a run's outputs and checkpoints for the run's lifetime (rule 2).

        with OutputLock([output, checkpoint]):
            run()

    Entering refuses at once (no waiting) with an `OutputError` naming the file and the PID
    of the process that holds it; the lock files are removed on release.
    """

    def __init__(self, paths: Iterable[str | Path | None]) -> None:
        from filelock import FileLock

        self.paths = [Path(p) for p in paths if p is not None]
        self._locks = [
            FileLock(lock_path(p), timeout=0, on_acquired=self._write_pid) for p in self.paths
        ]

    @staticmethod
    def _write_pid(fd: int) -> None:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)

    def acquire(self) -> OutputLock:
        """Take every lock or none (OutputError naming the file held elsewhere)."""
        from filelock import Timeout

        try:
            for path, lock in zip(self.paths, self._locks, strict=True):
                try:
                    path.parent.mkdir(parents=True, exist_ok=True)
                    lock.acquire()
                except Timeout:
                    raise OutputError(
                        f"{str(path)!r} is being written by another process "
                        f"({_holder(lock_path(path))}): wait for it to finish or choose "
                        "another output"
                    ) from None
                except OSError as exc:
                    raise OutputError(
                        f"cannot lock {str(path)!r}: {exc.strerror or exc}"
                    ) from None
        except BaseException:
            self.release()
            raise
        return self

    def release(self) -> None:
        """Release the locks held (their lock files removed)."""
        for path, lock in reversed(list(zip(self.paths, self._locks, strict=True))):
            if lock.is_locked:
                # unlinked while still held: a process that opened it meanwhile finds the
                # inode gone after its flock and takes a fresh file (filelock's protocol)
                lock_path(path).unlink(missing_ok=True)
                lock.release()

    def __enter__(self) -> OutputLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def claim_outputs(
    outputs: Iterable[str | Path | None],
    *,
    inputs: Iterable[str | Path | None] = (),
    overwrite: bool = False,
    replaceable: Iterable[str | Path | None] = (),
) -> OutputLock:
    """Rules 1 and 2 together: `check_outputs` now, and the (not yet taken) `OutputLock` on
    the same files, to hold for the run (``with claim_outputs([...]): run()``)."""
    outputs = list(outputs)
    check_outputs(outputs, inputs=inputs, overwrite=overwrite, replaceable=replaceable)
    return OutputLock(outputs)


def _holder(lock_file: Path) -> str:
    """'PID n' of the process holding a lock file, as far as it can be read."""
    try:
        pid = lock_file.read_text().split()[0]
    except (OSError, IndexError):
        return "PID unknown"
    return f"PID {pid}"


def save_figure(figure: object, path: str | Path, dpi: int = 120) -> Path:
    """``figure.savefig`` (matplotlib) through `atomic_path`; returns the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        figure.savefig(tmp, dpi=dpi)
    return path
