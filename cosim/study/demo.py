"""The one-minute demo: buzz at M 0.82 with the shipped ROM, through the FMU master.

    demo = run_demo("buzzsim_demo")       # builds rom.fmu + hinge.fmu, co-simulates, analyses
    print(demo.analysis.reduced_frequency, demo.paper_k)

1. The ROM FMU is built from the shipped model (`rom.data.default_model_path`) and the hinge
   FMU (eq. 4, I_H = 0.554 kg m^2/m, k = 0, q_inf of `FreeStream(0.82)`) into ``output_dir``.
2. `cosim.coupling.buzz.run_buzz` couples them (Gauss-Seidel, communication step = the ROM's sample
   time), released at rest from delta_start = 4 deg (the paper's M 0.82 case, Sec. 4.1).
3. `cosim.coupling.analysis.analyze_buzz` gives the buzz frequency, k = 2 pi f c / U_inf and the
   limit-cycle amplitude on the second half of the run; they are compared with Table 1.
   A ROM is valid only within the deflections it was trained on: if the oscillation grows out
   of that range (the model file's ``training_delta_max`` attribute, rad), the analysis and
   the plot cover the run up to there (the whole run, beyond it, stays in the HDF5 and CSV),
   and ``left_range_at`` says when.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.coupling.analysis import BuzzAnalysis, analyze_buzz
from cosim.study.paper_reference import BUZZ_DELTA_START_DEG, INERTIA, TABLE1_K_BUZZ

DEMO_MACH = 0.82


@dataclass(frozen=True)
class DemoResult:
    """What `run_demo` made: the analysis, the files written and the timings (s)."""

    analysis: BuzzAnalysis | None
    paper_k: float
    model: Path
    files: list[Path]
    build_time: float
    run_time: float
    status: str
    delta_range: float | None = None
    left_range_at: float | None = None


def training_range(model: str | Path) -> float | None:
    """Largest |delta| (rad) of the model's training data, if its file records it."""
    import h5py

    with h5py.File(model, "r") as f:
        value = f.attrs.get("training_delta_max")
    return None if value is None else float(value)


def run_demo(
    output_dir: str | Path = "buzzsim_demo",
    *,
    model: str | Path | None = None,
    t_end: float = 0.5,
    delta_start_deg: float = BUZZ_DELTA_START_DEG[DEMO_MACH],
    on_step: Callable[[int, int], None] | None = None,
) -> DemoResult:
    """Build the ROM and hinge FMUs, co-simulate buzz at M 0.82, analyse and save.

    Parameters
    ----------
    output_dir
        Folder for rom.fmu, hinge.fmu, demo.h5 (result + analysis, provenance), demo.csv and
        demo.png (delta and C_MH with their spectra).
    model
        A trained ROM (HDF5); default the shipped one (`rom.data.default_model_path`).
    t_end
        Simulated time, s (the analysis uses its second half).
    delta_start_deg
        Initial deflection, deg (> 0 trailing edge up); the paper's case: 4 deg.
    on_step
        Progress callback on_step(n_done, n_total).
    """
    from cosim.coupling.buzz import run_buzz
    from cosim.coupling.plots import plot_buzz
    from cosim.coupling.runner import save_outputs
    from cosim.export.fmu_build import build_fmu
    from rom.data import default_model_path
    from solver.freestream import FreeStream

    out = Path(output_dir)
    model_path = Path(model) if model is not None else default_model_path()
    start = time.perf_counter()
    fs = FreeStream(mach=DEMO_MACH)
    rom_fmu = build_fmu("rom", out / "rom.fmu", resources={"rom_model.h5": model_path})
    hinge_fmu = build_fmu(
        "hinge",
        out / "hinge.fmu",
        parameters={"I_H": INERTIA, "k": 0.0, "q_inf": fs.q_inf, "c_ref": fs.c_ref},
    )
    built = time.perf_counter()
    result = run_buzz(
        rom_fmu,
        mach=DEMO_MACH,
        delta_start_deg=delta_start_deg,
        t_end=t_end,
        inertia=INERTIA,
        hinge_fmu=hinge_fmu,
        on_step=on_step,
    )
    ran = time.perf_counter()
    t, delta, cmh = result.time, result["hinge.delta"], result["aero.C_MH"]
    limit = training_range(model_path)
    outside = np.flatnonzero(np.abs(delta) > limit) if limit is not None else np.array([], int)
    n = int(outside[0]) if outside.size else len(t)
    analysis = None
    if n >= 16:  # on the second half of a full run; on all of a run cut at the range
        transient = 0.5 if n == len(t) else 0.0
        analysis = analyze_buzz(t[:n], delta[:n], cmh[:n], u_inf=fs.u_inf, transient=transient)
    files = [rom_fmu, hinge_fmu]
    files += save_outputs(
        result,
        hdf5=out / "demo.h5",
        csv=out / "demo.csv",
        analysis=analysis,
        settings={
            "demo": {
                "model": str(model_path),
                "mach": DEMO_MACH,
                "delta_start_deg": delta_start_deg,
                "t_end": t_end,
                "inertia": INERTIA,
                "paper_k_table1": TABLE1_K_BUZZ[DEMO_MACH],
                "training_delta_max": limit,
            }
        },
    )
    if n >= 16:
        title = f"ROM buzz, M {DEMO_MACH}" + (
            f" (up to t = {t[n - 1]:.3f} s: |delta| leaves the training range)" if outside.size
            else ""
        )  # fmt: skip
        files.append(
            plot_buzz(t[:n], delta[:n], cmh[:n], out / "demo.png", analysis=analysis, title=title)
        )
    return DemoResult(
        analysis=analysis,
        paper_k=TABLE1_K_BUZZ[DEMO_MACH],
        model=model_path,
        files=files,
        build_time=built - start,
        run_time=ran - built,
        status=result.status,
        delta_range=limit,
        left_range_at=float(t[n]) if outside.size else None,
    )
