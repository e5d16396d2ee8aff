"""The resumable pipeline (cosim.study.reproduce): cache keys, skipping finished stages, resuming
from a checkpoint after a crash, failure propagation, concurrent execution.

The stages here are small synthetic functions (module level, so an executor can run them);
the CFD-backed stages are tested in test_reproduce_cfd.py.
"""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import h5py
import numpy as np
import pytest

from cosim.study.reproduce import Pipeline, Stage, stage_key
from solver.errors import ConfigError


class Crash(RuntimeError):
    pass


def _count(log: str, name: str) -> None:
    with open(log, "a") as f:
        f.write(name + "\n")


def square_stage(ctx, *, values, log):
    """Writes values**2; counts its calls in `log`."""
    _count(log, ctx.name)
    ctx.output.create_dataset("y", data=np.asarray(values, dtype=float) ** 2)


def sum_stage(ctx, *, log):
    """Sums the `y` of every input."""
    _count(log, ctx.name)
    total = 0.0
    for path in ctx.inputs.values():
        with h5py.File(path, "r") as f:
            total += float(f["y"][()].sum())
    ctx.output.attrs["total"] = total


def counting_stage(ctx, *, n, crash_at, log):
    """Counts 0..n-1 with a checkpoint after every item; raises Crash once at `crash_at`
    (a marker file says it crashed already), resuming from the checkpoint on the rerun."""
    _count(log, ctx.name)
    done = 0
    items: list[int] = []
    if ctx.checkpoint.is_file():
        with h5py.File(ctx.checkpoint, "r") as f:
            items = list(f["items"][()])
        done = len(items)
    marker = Path(log + ".crashed")
    for i in range(done, n):
        if i == crash_at and not marker.exists():
            marker.write_text("yes")
            raise Crash(f"crash at item {i}")
        items.append(i * i)
        with h5py.File(ctx.checkpoint, "w") as f:
            f.create_dataset("items", data=np.asarray(items))
    ctx.output.create_dataset("items", data=np.asarray(items))
    ctx.output.attrs["resumed_from"] = done


def failing_stage(ctx, *, log):
    _count(log, ctx.name)
    raise Crash("this stage always fails")


def _calls(log: Path) -> list[str]:
    return log.read_text().split() if log.exists() else []


def _pipeline(root: Path, log: Path, values=(1.0, 2.0)) -> Pipeline:
    pipe = Pipeline(root)
    pipe.add(Stage("a", square_stage, {"values": list(values), "log": str(log)}))
    pipe.add(Stage("b", square_stage, {"values": [3.0], "log": str(log)}))
    pipe.add(Stage("total", sum_stage, {"log": str(log)}, depends=("a", "b")))
    return pipe


def test_second_run_skips_finished_stages(tmp_path):
    log = tmp_path / "calls.log"
    first = _pipeline(tmp_path / "run", log).run()
    assert [r.status for r in first] == ["done", "done", "done"]
    second = _pipeline(tmp_path / "run", log).run()
    assert [r.status for r in second] == ["cached", "cached", "cached"]
    assert _calls(log) == ["a", "b", "total"]  # nothing ran twice
    with h5py.File(second[-1].path) as f:
        assert f.attrs["total"] == 1.0 + 4.0 + 9.0
        assert json.loads(f.attrs["parameters"]) == {"log": str(log)}
        assert f.attrs["stage"] == "total" and "code_version" in f.attrs
    manifest = json.loads((tmp_path / "run" / "manifest.json").read_text())
    assert manifest["total"]["depends"] == ["a", "b"]


def test_changed_parameter_reruns_the_stage_and_its_dependents_only(tmp_path):
    log = tmp_path / "calls.log"
    _pipeline(tmp_path / "run", log).run()
    reports = _pipeline(tmp_path / "run", log, values=(1.0, 5.0)).run()
    assert {r.name: r.status for r in reports} == {"a": "done", "b": "cached", "total": "done"}
    assert _calls(log) == ["a", "b", "total", "a", "total"]
    with h5py.File(reports[-1].path) as f:
        assert f.attrs["total"] == 1.0 + 25.0 + 9.0


def test_key_is_a_function_of_the_values_only():
    a = stage_key("s", {"x": np.array([1.0, 2.0]), "y": {"p": 1, "q": (2, 3)}}, {"u": "k1"})
    b = stage_key("s", {"y": {"q": [2, 3], "p": 1}, "x": [1.0, 2.0]}, {"u": "k1"})
    assert a == b
    assert stage_key("s", {"x": [1.0, 2.0000001]}, {}) != stage_key("s", {"x": [1.0, 2.0]}, {})
    assert stage_key("s", {}, {"u": "k1"}) != stage_key("s", {}, {"u": "k2"})
    with pytest.raises(ConfigError, match="cannot be hashed"):
        stage_key("s", {"f": object()}, {})


def test_crash_keeps_the_checkpoint_and_the_rerun_resumes_from_it(tmp_path):
    log = tmp_path / "calls.log"

    def pipe() -> Pipeline:
        p = Pipeline(tmp_path / "run")
        p.add(Stage("count", counting_stage, {"n": 6, "crash_at": 4, "log": str(log)}))
        return p

    with pytest.raises(Crash, match="item 4"):
        pipe().run()
    p = pipe()
    assert not p.is_done("count")
    assert p.checkpoint_path("count").is_file()
    assert not list((tmp_path / "run" / "stages").glob("*.part"))  # no torn output left
    reports = p.run()
    assert reports[0].status == "done"
    with h5py.File(p.output_path("count")) as f:
        assert f.attrs["resumed_from"] == 4  # the four items before the crash were kept
        assert list(f["items"][()]) == [0, 1, 4, 9, 16, 25]
    assert not p.checkpoint_path("count").exists()  # cleaned once the output is in place


def test_failure_stops_dependents_but_not_independent_stages(tmp_path):
    log = tmp_path / "calls.log"
    p = Pipeline(tmp_path / "run")
    p.add(Stage("bad", failing_stage, {"log": str(log)}))
    p.add(Stage("good", square_stage, {"values": [2.0], "log": str(log)}))
    p.add(Stage("after_bad", sum_stage, {"log": str(log)}, depends=("bad",)))
    events = []
    with pytest.raises(Crash, match="always fails"):
        p.run(on_event=events.append)
    status = {e.name: e.status for e in events}
    assert status == {"bad": "failed", "good": "done", "after_bad": "failed"}
    assert "after_bad" not in _calls(log)


def test_executor_runs_independent_stages_and_gives_the_same_results(tmp_path):
    log = tmp_path / "calls.log"
    serial = _pipeline(tmp_path / "serial", log).run()
    with ThreadPoolExecutor(max_workers=2) as ex:
        parallel = _pipeline(tmp_path / "parallel", log).run(executor=ex)
    assert [r.status for r in parallel] == ["done"] * 3
    with h5py.File(serial[-1].path) as f1, h5py.File(parallel[-1].path) as f2:
        assert f1.attrs["total"] == f2.attrs["total"]


def test_only_the_requested_stages_and_their_dependencies_run(tmp_path):
    log = tmp_path / "calls.log"
    reports = _pipeline(tmp_path / "run", log).run(["a"])
    assert [r.name for r in reports] == ["a"]
    assert _calls(log) == ["a"]


def test_bad_pipelines_are_refused_with_a_clear_message(tmp_path):
    p = Pipeline(tmp_path)
    with pytest.raises(ConfigError, match="depends on \\['nope'\\]"):
        p.add(Stage("x", sum_stage, {"log": "l"}, depends=("nope",)))
    p.add(Stage("x", sum_stage, {"log": "l"}))
    with pytest.raises(ConfigError, match="added twice"):
        p.add(Stage("x", sum_stage, {"log": "l"}))
    with pytest.raises(ConfigError, match="not known"):
        p.run(["y"])
    with pytest.raises(ConfigError, match="not allowed"):
        Stage("bad name/", sum_stage)


def test_a_stage_locked_by_a_live_process_is_left_alone_and_a_stale_lock_is_taken(tmp_path):
    import os
    import socket
    import subprocess

    log = tmp_path / "calls.log"
    pipe = _pipeline(tmp_path / "run", log)
    lock = pipe.lock_path("a")
    lock.parent.mkdir(parents=True)
    lock.write_text(f"{socket.gethostname()}:{os.getpid()}")  # this test process: alive
    reports = {r.name: r.status for r in pipe.run()}
    assert reports == {"a": "busy", "b": "done", "total": "skipped"}
    assert "a" not in _calls(log)
    gone = subprocess.Popen(["true"])
    gone.wait()
    lock.write_text(f"{socket.gethostname()}:{gone.pid}")  # its process has ended
    reports = {r.name: r.status for r in _pipeline(tmp_path / "run", log).run()}
    assert reports == {"a": "done", "b": "cached", "total": "done"}
    assert not lock.exists()


def test_solver_fingerprint_reads_the_solver_sources():
    """The fingerprint that keys the CFD stages hashes the solver's files (a path that misses
    them would hash nothing and keep stale caches after a solver change)."""
    from cosim.study.reproduce_stages import SOLVER_DIR

    assert (SOLVER_DIR / "stepper.py").is_file()
    assert len(list(SOLVER_DIR.glob("*.py"))) > 10
