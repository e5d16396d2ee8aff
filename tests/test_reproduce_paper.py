"""The whole reproduce pipeline on a tiny study (slow: about a minute of CFD on the coarse
grid): every stage finishes, a rerun skips all of them, the report's tables hold the numbers of
the stage files, and the harmonic CFD runs move between the paper's -12 and +9 deg."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

from cosim.study.paper_study import PaperStudy, harmonic_name, paper_pipeline
from cosim.study.reproduce_paper import reproduce_paper

pytestmark = pytest.mark.slow

TINY = PaperStudy(
    train_steps=300,
    cfd_extra={"steady_max_iter": 50, "subiter_max": 5},
    max_order=8,
    n_monte_carlo=2,
    harmonic_k=(0.8,),
    harmonic_periods=2.0,
    buzz_machs=(0.82,),
    buzz_t_end=0.02,
    cfd_fmu_machs=(),
    checkpoint_every=50,
)


def test_tiny_study_end_to_end(tmp_path):
    reports = reproduce_paper(TINY, tmp_path / "run", workers=0, report_dir=tmp_path / "doc")
    assert {r.status for r in reports} == {"done"}
    again = reproduce_paper(TINY, tmp_path / "run", workers=0, report_dir=tmp_path / "doc")
    assert {r.status for r in again} == {"cached"}
    pipe = paper_pipeline(TINY, tmp_path / "run")
    with h5py.File(pipe.output_path(harmonic_name(0.8))) as f:
        delta = np.degrees(f["history/delta"][()])
    assert delta.max() == pytest.approx(9.0, abs=0.1) and delta.min() == pytest.approx(-12, abs=0.1)
    md = (tmp_path / "doc" / "paper.md").read_text()
    assert "Table 2" in md and "Table 1" in md
    for name in ("fig05_07_training.png", "fig08_harmonic.png", "fig11_buzz_M0.82.png"):
        assert (tmp_path / "doc" / "paper" / name).is_file()
    with (
        h5py.File(tmp_path / "doc" / "paper" / "tables.h5") as t,
        h5py.File(pipe.output_path("rom_training_fit")) as fit,
        h5py.File(pipe.output_path("rom_buzz")) as buzz,
    ):
        assert t.attrs["q_training"] == fit.attrs["fit_factor_CMH"]
        q = t["table3_q_buzz"].attrs["M0.82_CMH"]
        assert q == buzz["M0.82"].attrs["fit_factor_CMH"] and math.isfinite(q)
