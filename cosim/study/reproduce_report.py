"""The report of the reproduced study: our numbers beside the paper's (Tables 1-3, Sec. 5),
figures corresponding to the paper's Figures 5, 7-9 and 11-13, and the tables as HDF5.

    write_report(pipe, study, "docs/validation")   # -> paper.md, paper/*.png, paper/tables.h5

Everything is read from the finished stage outputs of the pipeline (nothing is recomputed but
the buzz analysis, `solver.buzz_analysis.analyze_buzz`, on the second half of each free run).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cosim.study import paper_reference as ref
from cosim.study.paper_study import PaperStudy, buzz_name, harmonic_name, paper_pipeline
from cosim.study.reproduce import Pipeline
from cosim.study.reproduce_stages import read_history
from solver.buzz_analysis import BuzzAnalysis, analyze_buzz

U_INF = 270.0


def _h5(path: Path):
    import h5py

    return h5py.File(path, "r")


def _attrs(path: Path, group: str = "/") -> dict[str, Any]:
    with _h5(path) as f:
        return dict(f[group].attrs)


@dataclass(frozen=True)
class BuzzRun:
    """One free run: its time history and analysis (None when too short)."""

    label: str
    t: np.ndarray
    delta: np.ndarray
    cmh: np.ndarray
    wall_s: float
    analysis: BuzzAnalysis | None
    ended: str = ""


def _analyse(label: str, t, delta, cmh, wall: float, ended: str = "") -> BuzzRun:
    """Buzz analysis on the second half of a complete run, on all of a run cut short (a run
    stopped early, or a ROM run cut where it leaves its training range)."""
    n = int(np.count_nonzero(np.isfinite(delta)))  # a run stopped early: its finite part
    t, delta, cmh = t[:n], delta[:n], cmh[:n]
    analysis = None
    if len(t) >= 16:
        transient = 0.0 if ended else 0.5
        analysis = analyze_buzz(t, delta, cmh, u_inf=U_INF, transient=transient)
    if not ended and n > 1:
        ended = f"t = {t[n - 1]:.3f} s"
    return BuzzRun(label, np.asarray(t), np.asarray(delta), np.asarray(cmh), wall, analysis, ended)


def _buzz_runs(pipe: Pipeline, mach: float) -> list[BuzzRun]:
    runs = []
    cfd = pipe.output_path(buzz_name("cfd", mach))
    hist = read_history(cfd)
    attrs = _attrs(cfd, "history")
    runs.append(
        _analyse("CFD monolithic", hist["t"], hist["delta"], hist["CMH"], _unsteady_wall(attrs),
                 str(attrs.get("stop", "")))
    )  # fmt: skip
    name = buzz_name("cfdfmu", mach)
    if name in pipe.stages and pipe.is_done(name):
        with _h5(pipe.output_path(name)) as f:
            g = f["cosim"]
            runs.append(
                _analyse("CFD FMU (master)", g["t"][()], g["delta"][()], g["CMH"][()],
                         float(g.attrs["wall_time_s"]), _ended(g.attrs))
            )  # fmt: skip
    with _h5(pipe.output_path("rom_buzz")) as f:
        g = f[f"M{mach:.2f}"]
        n = int(g.attrs["valid_steps"]) + 1  # within the ROM's training range
        ended = _ended(g.attrs)
        if n < len(g["t"]):
            ended = f"|delta| leaves the ROM's training range at t = {g['t'][n]:.3f} s"
        runs.append(
            _analyse("ROM FMU (master)", g["t"][:n], g["delta"][:n], g["CMH"][:n],
                     float(g.attrs["wall_time_s"]) * n / len(g["t"]), ended)
        )  # fmt: skip
    return runs


def _ended(attrs: Any) -> str:
    """How a master run ended, from its status and message ("" when completed)."""
    if str(attrs["status"]) == "completed":
        return ""
    return f"{attrs['status']}: {str(attrs['message'])[:120]}"


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_training(pipe: Pipeline, path: Path) -> float:
    """Figure 5 + 7: the APRBS and C_MH of CFD and ROM (mean +- 2 std); returns Q."""
    plt = _plt()
    hist = read_history(pipe.output_path("cfd_training"))
    with _h5(pipe.output_path("rom_training_fit")) as f:
        mean, std = f["CMH_rom"][()], f["CMH_rom_std"][()]
        q = float(f.attrs["fit_factor_CMH"])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 6), sharex=True, constrained_layout=True)
    ax1.plot(hist["t"], np.degrees(hist["delta"]), lw=0.8)
    ax1.set(ylabel="delta [deg]", title="training signal: APRBS (paper Fig. 5)")
    ax2.plot(hist["t"], hist["CMH"], "k", lw=1.0, label="CFD (buzzsim Euler)")
    ax2.plot(hist["t"], mean, "C1", lw=0.8, label="ROM ensemble mean")
    ax2.fill_between(hist["t"], mean - 2 * std, mean + 2 * std, color="C1", alpha=0.3, lw=0)
    ax2.set(xlabel="t [s]", ylabel="C_MH [-]",
            title=f"free run on the training signal (paper Fig. 7): Q = {q:.2f} %")  # fmt: skip
    ax2.legend(loc="upper right")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return q


def figure_harmonic(pipe: Pipeline, study: PaperStudy, path_t: Path, path_f: Path) -> dict:
    """Figures 8 (C_MH(t)) and 9 (spectra) for every k; returns {k: (Q, Q_all)}."""
    from solver.buzz_analysis import amplitude_spectrum

    plt = _plt()
    n = len(study.harmonic_k)
    cols = 2 if n > 1 else 1
    rows = math.ceil(n / cols)
    fig_t, ax_t = plt.subplots(rows, cols, figsize=(11, 3.2 * rows), squeeze=False,
                               constrained_layout=True)  # fmt: skip
    fig_f, ax_f = plt.subplots(rows, cols, figsize=(11, 3.2 * rows), squeeze=False,
                               constrained_layout=True)  # fmt: skip
    table = {}
    with _h5(pipe.output_path("rom_harmonic")) as f:
        for i, k in enumerate(study.harmonic_k):
            hist = read_history(pipe.output_path(harmonic_name(k)))
            g = f[harmonic_name(k).removeprefix("cfd_")]
            mean = g["CMH_rom"][()]
            table[k] = (float(g.attrs["fit_factor_CMH"]), float(g.attrs["fit_factor_CMH_all"]))
            a, b = ax_t[i // cols, i % cols], ax_f[i // cols, i % cols]
            a.plot(hist["t"], hist["CMH"], "k", lw=1.0, label="CFD")
            a.plot(hist["t"], mean, "C1--", lw=1.0, label="ROM")
            a.set(title=f"k = {k:g}: Q = {table[k][0]:.2f} %", xlabel="t [s]", ylabel="C_MH")
            for y, style, label in ((hist["CMH"], "k", "CFD"), (mean, "C1--", "ROM")):
                freq, amp = amplitude_spectrum(hist["t"], y)
                b.plot(freq, amp, style, lw=1.0, label=label)
            b.set(xlim=(0, 200), title=f"k = {k:g}", xlabel="f [Hz]", ylabel="|C_MH| amplitude")
            a.legend(loc="upper right")
            b.legend(loc="upper right")
    fig_t.suptitle("harmonic aileron motion, delta -12/+9 deg, M 0.82 (paper Fig. 8)")
    fig_f.suptitle("spectra of C_MH, harmonic motion (paper Fig. 9)")
    fig_t.savefig(path_t, dpi=110)
    fig_f.savefig(path_f, dpi=110)
    plt.close(fig_t)
    plt.close(fig_f)
    return table


def figure_buzz(runs: list[BuzzRun], mach: float, figure: int, path: Path) -> None:
    """Figures 11-13: delta(t) and C_MH(t) of every free run at one Mach number."""
    plt = _plt()
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 6), sharex=True, constrained_layout=True)
    styles = {"CFD monolithic": "k-", "CFD FMU (master)": "C0:", "ROM FMU (master)": "C1--"}
    for run in runs:
        style = styles.get(run.label, "-")
        ax1.plot(run.t, np.degrees(run.delta), style, lw=1.0, label=run.label)
        ax2.plot(run.t, run.cmh, style, lw=1.0, label=run.label)
    ax1.set(ylabel="delta [deg]",
            title=f"free aileron, M {mach:.2f}, alpha -1 deg, I_H = {ref.INERTIA} (paper Fig. "
                  f"{figure})")  # fmt: skip
    ax2.set(xlabel="t [s]", ylabel="C_MH [-]")
    ax1.legend(loc="upper right")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _fmt(value: float, digits: int = 2) -> str:
    return "-" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"


def _k_of(run: BuzzRun) -> float:
    a = run.analysis
    return math.nan if a is None or a.periods < 1 else a.reduced_frequency


def variant_rows(pipe: Pipeline, study: PaperStudy, label: str) -> list[str]:
    """One markdown row of a ROM variant: delays, local models, training time, fit factors
    (training, harmonic per k, buzz delta and C_MH per Mach); "-" where a stage is missing."""

    def get(stage: str, group: str, key: str) -> float:
        if not pipe.is_done(stage):
            return math.nan
        with _h5(pipe.output_path(stage)) as f:
            return float(f[group].attrs[key]) if group in f else math.nan

    if not pipe.is_done("rom"):
        return []
    rom_attrs = _attrs(pipe.output_path("rom"))
    q_h = " / ".join(
        _fmt(get("rom_harmonic", harmonic_name(k).removeprefix("cfd_"), "fit_factor_CMH"), 1)
        for k in study.harmonic_k
    )
    q_b = " / ".join(
        f"{_fmt(get('rom_buzz', f'M{m:.2f}', 'fit_factor_delta'), 1)}, "
        f"{_fmt(get('rom_buzz', f'M{m:.2f}', 'fit_factor_CMH'), 1)}"
        for m in study.buzz_machs
    )
    n_lm = [int(v) for v in np.atleast_1d(rom_attrs["n_local_models"])]
    return [
        f"| {label} | {rom_attrs['input_delays']}, {rom_attrs['output_delays']} | "
        f"{min(n_lm)}-{max(n_lm)} | {float(rom_attrs['train_wall_s']):.0f} | "
        f"{_fmt(get('rom_training_fit', '/', 'fit_factor_CMH'), 1)} | {q_h} | {q_b} |"
    ]


def write_report(
    pipe: Pipeline,
    study: PaperStudy,
    out_dir: str | Path,
    variants: dict[str, PaperStudy] | None = None,
) -> Path:
    """paper.md, paper/*.png and paper/tables.h5 under ``out_dir``; returns paper.md.

    ``variants``: other studies on the same pipeline folder (e.g. other ROM delays) whose
    ROM stages are listed beside the main one, label -> study. A hand-written
    ``paper_notes.md`` in ``out_dir`` (the discussion of the results) is appended.
    """
    import h5py

    out_dir = Path(out_dir)
    fig_dir = out_dir / "paper"
    fig_dir.mkdir(parents=True, exist_ok=True)
    q_train = figure_training(pipe, fig_dir / "fig05_07_training.png")
    q_harm = figure_harmonic(
        pipe, study, fig_dir / "fig08_harmonic.png", fig_dir / "fig09_harmonic_spectra.png"
    )
    figures = {0.82: 11, 0.83: 12, 0.80: 13}
    buzz: dict[float, list[BuzzRun]] = {}
    q_buzz: dict[float, tuple[float, float, int]] = {}
    with _h5(pipe.output_path("rom_buzz")) as f:
        for mach in study.buzz_machs:
            g = f[f"M{mach:.2f}"]
            q_buzz[mach] = (
                float(g.attrs["fit_factor_delta"]),
                float(g.attrs["fit_factor_CMH"]),
                int(g.attrs["compared_steps"]),
            )
    for mach in study.buzz_machs:
        buzz[mach] = _buzz_runs(pipe, mach)
        fig = figures.get(round(mach, 2), 0)
        figure_buzz(buzz[mach], mach, fig, fig_dir / f"fig{fig:02d}_buzz_M{mach:.2f}.png")

    orders = _attrs(pipe.output_path("orders"))
    rom_attrs = _attrs(pipe.output_path("rom"))
    train = _attrs(pipe.output_path("cfd_training"), "history")
    fit_attrs = _attrs(pipe.output_path("rom_training_fit"))
    speed = _speedups(pipe, study, buzz, train, rom_attrs, fit_attrs)

    with h5py.File(fig_dir / "tables.h5", "w") as f:
        from solver.provenance import write_provenance

        write_provenance(f, {"study": study.as_dict()})
        t1 = f.create_group("table1_k_buzz")
        for mach, runs in buzz.items():
            g = t1.create_group(f"M{mach:.2f}")
            g.attrs["paper"] = ref.TABLE1_K_BUZZ.get(round(mach, 2), math.nan)
            for run in runs:
                g.attrs[run.label] = _k_of(run)
        t2 = f.create_group("table2_q_harmonic")
        for k, (q, q_all) in q_harm.items():
            t2.attrs[f"k{k:g}"] = q
            t2.attrs[f"k{k:g}_all"] = q_all
        t3 = f.create_group("table3_q_buzz")
        for mach, (qd, qc, _) in q_buzz.items():
            t3.attrs[f"M{mach:.2f}_delta"] = qd
            t3.attrs[f"M{mach:.2f}_CMH"] = qc
        f.attrs["q_training"] = q_train
        sp = f.create_group("speedup")
        for key, value in speed.items():
            sp.attrs[key] = value

    text = _markdown(pipe, study, q_train, q_harm, buzz, q_buzz, orders, rom_attrs, train, speed)
    compare = sorted({v.delays for v in (variants or {}).values() if v.delays is not None})
    if compare:
        base = _command(study)
        text = text.replace(base, f"{base} --compare-delays {','.join(map(str, compare))}", 1)
    rows = variant_rows(pipe, study, "Lipschitz orders (shipped)")
    for label, other in (variants or {}).items():
        rows += variant_rows(paper_pipeline(other, pipe.root), other, label)
    if len(rows) > 1:
        text += "\n".join(
            [
                "",
                "## ROM variants on the same CFD data",
                "",
                "Fit factors in %; harmonic per k "
                f"({', '.join(f'{k:g}' for k in study.harmonic_k)}); buzz Q(delta), Q(C_MH) per "
                f"Mach ({', '.join(f'{m:.2f}' for m in study.buzz_machs)}).",
                "",
                "| ROM | m, n | local models | training [s] | Q training | Q harmonic | Q buzz |",
                "| --- | --- | --- | --- | --- | --- | --- |",
                *rows,
                "",
            ]
        )
    notes = out_dir / "paper_notes.md"  # what people concluded: kept across regenerations
    if notes.is_file():
        text += "\n" + notes.read_text()
    md = out_dir / "paper.md"
    md.write_text(text)
    return md


def _unsteady_wall(history_attrs: dict[str, Any]) -> float:
    """Wall time of a CFD run without its steady initial solution (when that was recorded)."""
    steady = float(history_attrs.get("steady_wall_s", math.nan))
    total = float(history_attrs["cfd_wall_s"])
    return total - steady if math.isfinite(steady) else total


def _speedups(pipe, study, buzz, train, rom_attrs, fit_attrs) -> dict[str, float]:
    n_train = int(train["n_steps"])
    s = {
        "cfd_training_wall_s": float(train["cfd_wall_s"]),
        "cfd_training_steps": n_train,
        "cfd_s_per_step_forced": _unsteady_wall(train) / n_train,
        "rom_training_wall_s": float(rom_attrs["train_wall_s"]),
        "rom_s_per_step_simulate": float(fit_attrs["simulate_wall_s"]) / (n_train + 1),
    }
    mono, fmu_cfd, fmu_rom = [], [], []
    for runs in buzz.values():
        for run in runs:
            per_step = run.wall_s / max(len(run.t) - 1, 1)
            {"CFD monolithic": mono, "CFD FMU (master)": fmu_cfd, "ROM FMU (master)": fmu_rom}[
                run.label
            ].append(per_step)
    s["cfd_s_per_step_free_monolithic"] = float(np.median(mono))
    s["rom_fmu_s_per_step_master"] = float(np.median(fmu_rom))
    if fmu_cfd:
        s["cfd_fmu_s_per_step_master"] = float(np.median(fmu_cfd))
        s["speedup_rom_vs_cfd_through_master"] = (
            s["cfd_fmu_s_per_step_master"] / s["rom_fmu_s_per_step_master"]
        )
    s["speedup_rom_vs_cfd_per_step"] = (
        s["cfd_s_per_step_free_monolithic"] / s["rom_fmu_s_per_step_master"]
    )
    return s


def _markdown(pipe, study, q_train, q_harm, buzz, q_buzz, orders, rom_attrs, train, speed):
    cfd_cfg = json.loads(train["cfd_config"])
    n_lm = [int(v) for v in np.atleast_1d(rom_attrs["n_local_models"])]
    lines = [
        "# The paper's study reproduced with buzzsim",
        "",
        "Zahn & Breitsamter, *Aerospace* 2020, 7, 162 (URANS, ANSYS Fluent, 1.25 M cells) "
        "against buzzsim (2D Euler, own solver, "
        f"`{cfd_cfg['grid']}` grid) with the NFM-MLP ROM trained on buzzsim's own CFD. "
        "Made by `cosim.study.reproduce_paper` (command below); every number here is read from the "
        "stage files of that pipeline.",
        "",
        "```bash",
        _command(study),
        "```",
        "",
        "## Study size (reduced: what fits two shared cores in an evening)",
        "",
        "| item | paper | here |",
        "| --- | --- | --- |",
        f"| flow model, grid | URANS (Re 20.7e6), 1.25e6 cells | Euler, `{cfd_cfg['grid']}` "
        "level |",
        f"| APRBS training run | not stated (1150 CPU h) | {train['n_steps']} steps of "
        f"{cfd_cfg['dt']:g} s = {train['n_steps'] * cfd_cfg['dt']:.2f} s |",
        f"| delay orders (Lipschitz, 1 %) | m = n = {ref.DELAYS} | m = "
        f"{orders['input_delays']}, n = {orders['output_delays']} (searched up to "
        f"{study.max_order}); used m = {rom_attrs['input_delays']}, n = "
        f"{rom_attrs['output_delays']} |",
        f"| ensemble | N_MC = {ref.N_MONTE_CARLO}, <= 20 LLMs, MLP [5, 2] | N_MC = "
        f"{study.n_monte_carlo}, local models {n_lm}"
        f", MLP {list(study.mlp_hidden)} |",
        f"| harmonic runs | several periods | {study.harmonic_periods:g} period(s), Q after the "
        "first |",
        f"| buzz runs | not stated | {study.buzz_t_end:g} s each; CFD FMU through the master "
        f"at M {', '.join(f'{m:.2f}' for m in study.cfd_fmu_machs) or '-'} |",
        "",
        "## Training signal (Section 4.1, Figure 5)",
        "",
        *_signal_text(study, train, speed),
        "",
        "## Training fit (Figure 7)",
        "",
        f"Free-run fit factor on the training signal: **Q(C_MH) = {q_train:.2f} %** (paper "
        f"{ref.Q_TRAINING} %).",
        "",
        "![training](paper/fig05_07_training.png)",
        "",
        "## Harmonic motion, delta -12/+9 deg, M 0.82 (Table 2, Figures 8-9)",
        "",
        "| k | Q(C_MH) here | Q over the whole run | paper |",
        "| --- | --- | --- | --- |",
    ]
    for k, (q, q_all) in q_harm.items():
        paper = ref.TABLE2_Q_HARMONIC.get(k)
        lines.append(f"| {k:g} | {_fmt(q)} % | {_fmt(q_all)} % | {_fmt(paper)} % |")
    lines += [
        "",
        "![harmonic](paper/fig08_harmonic.png)",
        "![spectra](paper/fig09_harmonic_spectra.png)",
        "",
        "## Free aileron: buzz (Table 1, Table 3, Figures 11-13)",
        "",
        "Reduced frequency k = 2 pi f c / U_inf of the oscillation (zero crossings) on the second "
        "half of each complete run, on all of a run that ends early; amplitude of delta over the "
        "last period, behaviour from the ratio of the last to the first period's amplitude in "
        "that window.",
        "",
        "| Mach | run | k | f [Hz] | amplitude delta [deg] | behaviour | run ends | "
        "paper k (Table 1) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for mach, runs in buzz.items():
        for run in runs:
            a = run.analysis
            f_hz = a.frequency_zero_crossings if a is not None else math.nan
            amp = math.degrees(a.amplitude_delta) if a is not None else math.nan
            behaviour = a.behaviour if a is not None else "too short"
            if run.ended and not run.ended.startswith("t = "):
                behaviour = f"{behaviour}, then out of range"
            lines.append(
                f"| {mach:.2f} | {run.label} | {_fmt(_k_of(run), 3)} | {_fmt(f_hz)} | "
                f"{_fmt(amp)} | {behaviour} | {run.ended.replace('|', '&#124;')} | "
                f"{_fmt(ref.TABLE1_K_BUZZ.get(round(mach, 2)))} |"
            )
    lines += [
        "",
        "Fit factors of the ROM (through the master) against the monolithic CFD, over the "
        "steps where both are valid (the CFD run until it stops, the ROM within the deflections "
        "it was trained on):",
        "",
        "| Mach | Q(delta) here | paper | Q(C_MH) here | paper | steps compared |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for mach, (qd, qc, steps) in q_buzz.items():
        m = round(mach, 2)
        lines.append(
            f"| {mach:.2f} | {_fmt(qd)} % | {_fmt(ref.TABLE3_Q_DELTA.get(m))} % | {_fmt(qc)} % | "
            f"{_fmt(ref.TABLE3_Q_CMH.get(m))} % | {steps} |"
        )
    lines.append("")
    for mach in buzz:
        fig = {0.82: 11, 0.83: 12, 0.80: 13}.get(round(mach, 2), 0)
        lines.append(f"![buzz M {mach:.2f}](paper/fig{fig:02d}_buzz_M{mach:.2f}.png)")
    lines += [
        "",
        "## Computational effort (Section 5)",
        "",
        "Wall times on this machine (2 cores shared with other jobs: noisy), one core per run.",
        "",
        "| item | paper | here |",
        "| --- | --- | --- |",
        f"| CFD training data | {ref.CPU_HOURS['cfd_training_data']:g} CPU h | "
        f"{speed['cfd_training_wall_s'] / 3600:.3f} h ({speed['cfd_training_steps']} steps, "
        f"{speed['cfd_s_per_step_forced']:.3f} s/step) |",
        f"| ROM training (N_MC members) | {ref.CPU_HOURS['rom_training']:g} CPU h | "
        f"{speed['rom_training_wall_s']:.1f} s |",
        f"| CFD per physical step, free (monolithic) | - | "
        f"{speed['cfd_s_per_step_free_monolithic']:.3f} s |",
    ]
    if "cfd_fmu_s_per_step_master" in speed:
        lines.append(
            f"| CFD FMU per step through the master | - | "
            f"{speed['cfd_fmu_s_per_step_master']:.3f} s |"
        )
    lines += [
        f"| ROM FMU per step through the master | - | "
        f"{speed['rom_fmu_s_per_step_master'] * 1e6:.1f} us |",
        f"| ROM free run (`simulate`) per step | - | "
        f"{speed['rom_s_per_step_simulate'] * 1e6:.2f} us |",
        f'| speed-up ROM vs CFD per simulation step | ~100 ("two orders of magnitude") | '
        f"{speed['speedup_rom_vs_cfd_per_step']:.0f} |",
        "",
    ]
    lines += NOTES
    lines += ["", *_config_check(pipe)]
    return "\n".join(lines) + "\n"


def _config_check(pipe: Pipeline) -> list[str]:
    """Do all CFD runs share one effective configuration (but Mach and delta_start) and one
    solver source? Lists what differs, so a mixed campaign is visible."""
    configs, prints = {}, {}
    for name in pipe.stages:
        if name.startswith("cfd_") and pipe.is_done(name):
            attrs = _attrs(pipe.output_path(name))
            configs[name] = json.loads(_attrs(pipe.output_path(name), "history")["cfd_config"])
            prints[name] = str(attrs.get("solver_fingerprint", "?"))
    keys = set().union(*configs.values()) - {"mach", "delta_start"}
    differ = sorted(k for k in keys if len({json.dumps(c.get(k)) for c in configs.values()}) > 1)
    lines = ["## Consistency of the CFD runs", ""]
    if differ:
        lines.append("Fields of the effective CFD configuration that differ between runs:")
        lines.append("")
        for k in differ:
            values = ", ".join(f"{n}: {c.get(k)!r}" for n, c in configs.items())
            lines.append(f"- `{k}`: {values}")
    else:
        lines.append(
            "All CFD runs share one effective configuration (apart from Mach and delta_start)."
        )
    lines.append("")
    lines.append(
        "Solver source fingerprints (SHA-256 of solver/*.py at the start of each run): "
        + ", ".join(f"{n} `{p}`" for n, p in prints.items())
        + "."
    )
    return lines


def _signal_text(study: PaperStudy, train: dict[str, Any], speed: dict[str, float]) -> list[str]:
    """Why the APRBS looks as it does: its time scales from the buzz period (Table 1)."""
    dt = json.loads(train["cfd_config"])["dt"]
    k = ref.TABLE1_K_BUZZ[ref.TRAINING_MACH]
    f_b = k * U_INF / (2.0 * math.pi)
    t_b = 1.0 / f_b / dt
    n = int(train["n_steps"])
    hold = 0.5 * (study.min_hold + study.max_hold)
    return [
        f"An APRBS of the deflection within +-{study.delta_max_deg:g} deg (the paper's range, "
        "which covers the buzz amplitudes of -12/+9 deg of Steger & Bailey) at M 0.82, alpha "
        f"-1 deg. Its time scales come from the buzz period: at k = {k} (Table 1) "
        f"f_B = k U / (2 pi c) = {f_b:.1f} Hz, T_B = {t_b:.0f} steps of {dt:g} s.",
        "",
        f"- **Hold times {study.min_hold}..{study.max_hold} steps** (T_B/4 .. 2 T_B, drawn "
        "uniformly): the shortest holds put energy up to about twice the buzz frequency, the "
        "longest let the hinge moment settle towards its static value, so the ROM sees both "
        "the dynamics of buzz and the static map; the mean hold "
        f"({hold:.0f} steps, ~{hold / t_b:.1f} T_B) "
        "switches at about the buzz rate.",
        f"- **Ramps of at most {study.max_rate_deg:g} deg per step** "
        f"({study.max_rate_deg / dt:.0f} deg/s): a buzz cycle of 10 deg amplitude moves at "
        f"most 2 pi f_B 10 deg = {2 * math.pi * f_b * 10:.0f} deg/s, so the ramps cover twice "
        "the rates of buzz without the infinite rate of a jump (which buzz never shows and "
        "which would shake the mesh deformation).",
        f"- **Length {n} steps** ({n * dt:.2f} s, {n / t_b:.0f} buzz periods, about "
        f"{n / hold:.0f} levels) from the CPU budget: "
        "the run had to finish within 40 minutes on one of two shared cores; measured "
        f"{speed['cfd_s_per_step_forced']:.2f} s per step on the coarse grid "
        f"({speed['cfd_training_wall_s'] / 60:.0f} min in all). The first "
        f"{round(t_b)} steps hold 0 deg (the steady start).",
    ]


def _command(study: PaperStudy) -> str:
    default = PaperStudy()
    parts = ["buzzsim reproduce paper -o runs/paper --report-dir docs/validation"]
    options = {
        "grid": "--grid",
        "train_steps": "--train-steps",
        "n_monte_carlo": "--n-monte-carlo",
        "harmonic_periods": "--harmonic-periods",
        "buzz_t_end": "--buzz-t-end",
    }
    for name, flag in options.items():
        if getattr(study, name) != getattr(default, name):
            parts.append(f"{flag} {getattr(study, name)}")
    for name, flag in (("harmonic_k", "--harmonic-k"), ("buzz_machs", "--buzz-machs"),
                       ("cfd_fmu_machs", "--cfd-fmu-machs")):  # fmt: skip
        if getattr(study, name) != getattr(default, name):
            parts.append(f"{flag} {','.join(f'{v:g}' for v in getattr(study, name))}")
    return " ".join(parts)


NOTES = [
    "## Notes: where and why we differ",
    "",
    "- **Euler, not URANS.** buzzsim solves the inviscid Euler equations (RANS-SA is the "
    "solver's next step). Transonic aileron buzz of this airfoil is shock-induced with "
    "shock-boundary-layer interaction; without viscosity the shock sits further aft and is "
    "stronger, so hinge moments, the buzz onset Mach number and the buzz frequency differ from "
    "the paper's URANS values. The comparison that tests the method is ROM against *our* CFD, "
    "on the same grid; the paper's numbers are beside it for orientation.",
    "- **Coarse grid.** Every CFD run uses one grid level (the ROM must be compared with the "
    "CFD it was trained on); the coarse level was chosen so that the training run fits 40 "
    "minutes on one shared core. Grid convergence of C_MH is the solver's own validation "
    "(docs/validation/ of the solver).",
    "- **Shorter runs.** The training signal, the harmonic runs and the buzz runs are shorter "
    "than the paper's (table above); the fit factors of short free runs weigh the initial "
    "transient more.",
    "- **Sign convention.** delta > 0 is trailing edge up (the paper's Figure 11 quotes "
    "delta_start = -4 deg in its own convention for the same case).",
    "- **Figure 10** of the paper (a stable response at M 0.8, Re 1e6, alpha 0) is a viscous "
    "case with another Reynolds number; it is not part of this reproduction.",
    "- The paper's Table 3 compares ROM and CFD runs; ours compares the ROM FMU through the "
    "master with the monolithic (strongly coupled) CFD run.",
]
