"""What a run does after the master: buzz analysis, HDF5 + CSV + plot, and a TOML-run entry.

Outputs are written whatever the run's status, so a run stopped by Ctrl-C or an FMU error
keeps the steps it completed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from cosim.coupling.config import CosimConfig
from cosim.coupling.master import CosimResult, cosimulate
from solver.buzz_analysis import BuzzAnalysis, analyze_buzz
from solver.freestream import FreeStream

MIN_ANALYSIS_POINTS = 16


def analyze_result(
    result: CosimResult,
    *,
    delta: str,
    c_mh: str,
    mach: float = 0.82,
    transient: float = 0.5,
) -> BuzzAnalysis | None:
    """Buzz analysis of two recorded variables over the valid points of the run (None if
    fewer than `MIN_ANALYSIS_POINTS` are valid). A run cut short by leaving its operating range
    is analysed whole (transient 0): its second half alone would hide how it got there."""
    n = result.n_valid
    if n < MIN_ANALYSIS_POINTS:
        return None
    return analyze_buzz(
        result.time[:n],
        result[delta][:n],
        result[c_mh][:n],
        u_inf=FreeStream(mach=mach).u_inf,
        transient=transient if n == len(result.time) else 0.0,
    )


def save_outputs(
    result: CosimResult,
    *,
    hdf5: str | Path | None = None,
    csv: str | Path | None = None,
    plot: str | Path | None = None,
    analysis: BuzzAnalysis | None = None,
    delta: str = "hinge.delta",
    c_mh: str = "aero.C_MH",
    settings: Mapping[str, Any] | None = None,
    title: str = "",
) -> list[Path]:
    """Write the requested outputs (the plot, titled with the case, shows the valid points);
    returns the paths written."""
    from cosim.coupling import results

    written = []
    if hdf5:
        written.append(results.write_hdf5(result, hdf5, analysis=analysis, settings=settings))
    if csv:
        written.append(results.write_csv(result, csv))
    plottable = delta in result.values and c_mh in result.values
    n = result.n_valid
    if plot and plottable and n >= MIN_ANALYSIS_POINTS:
        from solver.buzz_plots import plot_buzz

        title = f"{title + ': ' if title else ''}{result.status}, {len(result.time) - 1} steps"
        if n < len(result.time):
            title += f" (shown up to t = {result.time[n - 1]:.4g} s: invalid beyond)"
        written.append(
            plot_buzz(
                result.time[:n], result[delta][:n], result[c_mh][:n], plot, analysis=analysis,
                title=title,
            )
        )
    return written


def run_config(
    config: CosimConfig,
    *,
    on_step: Callable[[int, int], None] | None = None,
    cache_dir: Path | None = None,
    resume: bool = False,
) -> tuple[CosimResult, BuzzAnalysis | None, list[Path]]:
    """Run a TOML configuration: co-simulate, analyze (if [analysis]) and write [output]
    (`resume`: continue from [output] checkpoint)."""
    outputs = dict(config.outputs)
    checkpoint = outputs.pop("checkpoint", None)
    result = cosimulate(
        config.fmu_specs(cache_dir),
        config.connections,
        config.options,
        on_step=on_step,
        checkpoint=checkpoint,
        checkpoint_every=int(outputs.pop("checkpoint_every", 0)),
        resume=resume,
    )
    spec = dict(config.analysis or {})
    analysis = analyze_result(result, **spec) if spec else None
    written = save_outputs(
        result,
        **outputs,
        analysis=analysis,
        delta=spec.get("delta", "hinge.delta"),
        c_mh=spec.get("c_mh", "aero.C_MH"),
        settings={"config_file": str(config.source)},
    )
    return result, analysis, written
