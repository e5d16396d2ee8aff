"""The paper's study run end to end: the pipeline of `cosim.study.paper_study`, on a local or
existing Dask cluster, then the report of `cosim.study.reproduce_report` (`buzzsim reproduce`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

from cosim.study.campaign import dask_executor
from cosim.study.paper_study import PaperStudy, paper_pipeline
from cosim.study.reproduce import StageReport
from cosim.study.reproduce_report import write_report


def reproduce_paper(
    study: PaperStudy,
    root: str | Path,
    *,
    stages: list[str] | None = None,
    report_dir: str | Path | None = None,
    workers: int = 2,
    scheduler: str | None = None,
    compare_delays: tuple[int, ...] = (),
    on_event: Callable[[StageReport], None] | None = None,
) -> list[StageReport]:
    """Run the pipeline of ``study`` under ``root`` and, when every stage is finished, write
    the report (paper.md, figures, tables) into ``report_dir`` (default root/report).

    Parameters
    ----------
    stages
        Run only these stages and those they depend on (default: all).
    workers
        Local Dask workers (`cosim.study.campaign.dask_executor`); 0: every stage in this process.
    scheduler
        Address of an existing Dask scheduler (then ``workers`` is not used).
    compare_delays
        Also train and validate ROMs with these fixed delays (m = n) on the same CFD data
        (e.g. the paper's 150) and list them beside the study's ROM in the report.
    on_event
        Called with each stage's `StageReport` (cached, done, failed).
    """
    pipe = paper_pipeline(study, root)
    variants = {f"m = n = {d}": dataclasses.replace(study, delays=d) for d in compare_delays}
    rom_stages = ["rom_training_fit", "rom_harmonic", "rom_buzz"]

    def run_all(executor: Any) -> list[StageReport]:
        reports = pipe.run(stages, executor=executor, on_event=on_event)
        for variant in variants.values():
            paper_pipeline(variant, root).run(rom_stages, executor=executor, on_event=on_event)
        return reports

    if workers == 0 and scheduler is None:
        reports = run_all(None)
    else:
        with dask_executor(scheduler, None if scheduler else workers) as executor:
            reports = run_all(executor)
    if stages is None:
        out = Path(report_dir) if report_dir else Path(root) / "report"
        write_report(pipe, study, out, variants=variants)
    return reports
