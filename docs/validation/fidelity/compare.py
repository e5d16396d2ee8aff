"""OpenFOAM vs buzzsim, same grids and cases: table, Cp / cf plots, HDF5 with provenance.

For each case of `of_case.CASES` with an OpenFOAM case folder (runs/<case>_<level>) and/or a
buzzsim results file: CL, CD (pressure + friction), CMH (pressure, about the hinge on the mean
line, `solver.loads`), the shock (steepest Cp rise on each side, x/c), the reversed-flow
(separated) extent on each side (wall faces whose cf has the sign of flow toward the LE), the
residual drop and iterations, the spread of CL / CMH over the last part of each run (flatness),
and the hinge-moment spring from the M 0.82 delta sweep (secant and central differences).
buzzsim's runs of the SA variants (`buzzsim_runs.py --sa-variant`, issue 15 item 4) and of the
smooth limiter (`--limiter van_albada_smooth`) join the table as codes "buzzsim <variant>" /
"buzzsim <limiter>" wherever their files exist (`BUZZSIM_RUNS`).
Writes fidelity_<level>.md, fidelity_<level>.h5 (every surface array and history; provenance),
cp_cf_<case>_<level>.png, history_<level>.png; each through a temporary file + os.replace.

    python docs/validation/fidelity/compare.py [--level coarse] [--tail 1000]
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
import re
import shutil
import sys
from pathlib import Path

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from buzzsim_runs import output as buzzsim_output  # noqa: E402
from of_case import CASES, case_dir  # noqa: E402
from of_read import OfCase, latest_time  # noqa: E402

from solver.files import atomic_path  # noqa: E402
from solver.loads import compute_loads, hinge_point  # noqa: E402
from solver.provenance import write_provenance  # noqa: E402
from solver.turbulence import SA_VARIANTS  # noqa: E402

RANS = HERE.parent / "rans"
REUSED = {  # buzzsim results of the same case and grid already in docs/validation/rans
    ("m080_a0_d0", "coarse", 1.3): RANS / "naca651213_cmh_sa_coarse_q1.3.h5",
    ("n0012_a10", "coarse", 1.3): RANS / "naca0012_sa_a10_coarse_q1.3.h5",
}


def hinge_by_side(x_wall: np.ndarray, y_wall: np.ndarray, cp: np.ndarray, alpha: float,
                  hinge: tuple[float, float]) -> dict[str, float]:  # fmt: skip
    """C_MH of the lower and the upper aileron surface (`compute_loads` on Cp of one side, the
    other set to 0: the hinge moment is linear in Cp)."""
    n = cp.size
    out = {}
    for name, keep in (("lower", np.arange(n) < n // 2), ("upper", np.arange(n) >= n // 2)):
        out[f"CMH_{name}"] = compute_loads(x_wall, y_wall, np.where(keep, cp, 0.0),
                                           alpha_deg=alpha, hinge=hinge).CMH  # fmt: skip
    return out


def surface_features(x: np.ndarray, cp: np.ndarray, cf: np.ndarray, side: np.ndarray) -> dict:
    """Shock (steepest dCp/dx, 0.2 < x < 0.95) and reversed-flow extent per side.
    Reversed flow: cf along +i has the sign opposite to the attached one (upper > 0, lower < 0)."""
    out = {}
    for name, s in (("upper", 1.0), ("lower", -1.0)):
        k = np.flatnonzero(side == s)
        k = k[np.argsort(x[k])]
        xs, cps, cfs = x[k], cp[k], cf[k] * s
        mid = 0.5 * (xs[1:] + xs[:-1])
        slope = np.diff(cps) / np.maximum(np.diff(xs), 1e-12)
        window = (mid > 0.2) & (mid < 0.95)
        j = np.flatnonzero(window)[np.argmax(slope[window])]
        out[f"shock_{name}"] = float(mid[j])
        out[f"shock_rise_{name}"] = float(slope[j])
        rev = xs[(cfs < 0.0) & (xs > 0.05)]
        out[f"sep_onset_{name}"] = float(rev.min()) if rev.size else float("nan")
        out[f"sep_end_{name}"] = float(rev.max()) if rev.size else float("nan")
        out[f"sep_faces_{name}"] = int(rev.size)
    return out


def of_wall_time(d: Path) -> tuple[float, float]:
    """(ExecutionTime, ClockTime) summed over the runs in the solver log."""
    logs = [d / f"log.{app}" for app in ("rhoSimpleFoam", "rhoPimpleFoam")]
    log = next((f for f in logs if f.is_file()), None)
    if log is None:
        return float("nan"), float("nan")
    total_e = total_c = 0.0
    last = (0.0, 0.0)
    for line in log.read_text().splitlines():
        m = re.match(r"ExecutionTime = ([0-9.e+-]+) s\s+ClockTime = ([0-9.e+-]+) s", line)
        if m:
            e, c = float(m.group(1)), float(m.group(2))
            if e < last[0]:  # a new run in the same log
                total_e, total_c = total_e + last[0], total_c + last[1]
            last = (e, c)
    return total_e + last[0], total_c + last[1]


def of_record(name: str, level: str, tail: int, q: float, time: str | None = None) -> dict | None:
    """The OpenFOAM record of a case at its latest written time, or at `time` (a run that
    diverged later: its histories are cut there)."""
    d = case_dir(name, level, wake_growth=q)
    if not (d / "buzzsim_case.json").is_file():
        return None
    try:
        t = time or latest_time(d)
    except FileNotFoundError:
        return None
    c = OfCase(d)
    cp, cf = c.cp(t), c.cf(t)
    xm = 0.5 * (c.x_wall[1:] + c.x_wall[:-1])
    side = np.where(np.arange(cp.size) < cp.size // 2, -1.0, 1.0)
    rec = {"time": t, **c.loads(t)}
    rec["CL"] += rec["CL_friction"]
    rec["CD"] += rec["CD_friction"]
    hist = c.force_history()
    res = c.residuals()
    keep = hist["iteration"] <= float(t)
    hist = {k: v[keep] for k, v in hist.items()}
    keep = res["iteration"] <= float(t)
    res = {k: v[keep] for k, v in res.items()}
    sel = hist["iteration"] > hist["iteration"][-1] - tail
    rec.update(
        iterations=int(res["iteration"][-1]),
        CL_range=float(np.ptp(hist["CL"][sel])), CD_range=float(np.ptp(hist["CD"][sel])),
        wall_exec_s=of_wall_time(d)[0], wall_clock_s=of_wall_time(d)[1],
    )  # fmt: skip
    for f in ("Ux", "Uy", "e", "p", "nuTilda"):
        r = res[f]
        rec[f"drop_{f}"] = float(np.log10(r[:5].max() / r[-50:].mean()))
        rec[f"level_{f}"] = float(np.log10(r[-50:].mean()))
    cmh = []
    for tt in sorted((p.name for p in d.iterdir() if re.fullmatch(r"[0-9]+", p.name)), key=int):
        if 0 < int(tt) <= int(t) and int(tt) >= int(t) - tail:
            cmh.append(c.loads(tt)["CMH"])
    rec["CMH_range"] = float(np.ptp(cmh)) if len(cmh) > 1 else float("nan")
    rec["CMH_mean"] = float(np.mean(cmh)) if cmh else float("nan")
    rec["CMH_samples"] = len(cmh)
    rec["CL_mean"] = float(np.mean(hist["CL"][sel]))
    rec.update(surface_features(xm, cp, cf, side))
    rec.update(hinge_by_side(c.x_wall, c.y_wall, cp, c.alpha, c.hinge))
    arrays = {"x": xm, "cp": cp, "cf": cf, "side": side, "history_iteration": hist["iteration"],
              "history_CL": hist["CL"], "history_CD": hist["CD"], **{
                  f"residual_{k}": v for k, v in res.items()}}  # fmt: skip
    return {"scalars": rec, "arrays": arrays}


def _buzzsim_wall(name: str, level: str, q: float) -> tuple[np.ndarray, np.ndarray]:
    """Wall nodes of the (deformed) grid of a case, as buzzsim builds them."""
    from solver.deform import AileronDeformer
    from solver.grid import make_grid

    cfg = CASES[name].config(level, q)
    grid = make_grid(cfg.airfoil, cfg.grid_spec())
    x, y = AileronDeformer(grid).nodes(cfg.delta_start)
    wall = slice(grid.i_te_lower, grid.i_te_upper + 1)
    return x[wall, 0], y[wall, 0]


BUZZSIM_RUNS = {  # table code: (SA variant, limiter) of buzzsim_runs.py
    ("buzzsim" if v == "sa" else f"buzzsim {v}"): (v, "van_albada") for v in SA_VARIANTS
} | {"buzzsim van_albada_smooth": ("sa", "van_albada_smooth")}


def buzzsim_record(
    name: str, level: str, tail: int, q: float, code: str = "buzzsim"
) -> dict | None:
    path = buzzsim_output(name, level, q, *BUZZSIM_RUNS[code])
    if not path.is_file() and code == "buzzsim":
        path = REUSED.get((name, level, q), path)
    if not path.is_file():
        return None
    with h5py.File(path, "r") as f:
        a = f.attrs
        rec = {k: float(a[k]) for k in ("CL", "CD", "CMH")}
        res = f["steady/residual"][...]
        s = {k: f["surface"][k][...] for k in ("x", "cp", "cf", "side")}
        rec["iterations"] = int(res.size)
        rec["drop"] = float(np.log10(res[0] / res[-1]))
        rec["wall_s"] = float(a["wall_s"]) if "wall_s" in a else float("nan")
        rec["file"] = str(path.relative_to(HERE.parent.parent.parent))
    pieces = path.with_suffix(".pieces.json")
    if pieces.is_file():
        p = json.loads(pieces.read_text())
        it = np.array([q["iteration"] for q in p])
        sel = it > it[-1] - tail
        cl_tail = [q["CL"] for q, k in zip(p, sel, strict=True) if k]
        cmh_tail = [q["CMH"] for q, k in zip(p, sel, strict=True) if k]
        rec["CL_range"], rec["CL_mean"] = float(np.ptp(cl_tail)), float(np.mean(cl_tail))
        rec["CMH_range"], rec["CMH_mean"] = float(np.ptp(cmh_tail)), float(np.mean(cmh_tail))
        s["pieces_iteration"] = it
        s["pieces_CL"] = np.array([q["CL"] for q in p])
        s["pieces_CMH"] = np.array([q["CMH"] for q in p])
    rec.update(surface_features(s["x"], s["cp"], s["cf"], s["side"]))
    case = CASES[name]
    st_x, st_y = _buzzsim_wall(name, level, q)
    rec.update(hinge_by_side(st_x, st_y, s["cp"], case.alpha_deg, hinge_point(case.airfoil)))
    s["residual"] = res
    return {"scalars": rec, "arrays": s}


def spring(records: dict, code: str, key: str = "CMH") -> dict[str, float]:
    """dCMH/d delta per rad from the M 0.82 sweep: secants from 0 and central differences, of
    the final values (key "CMH") or of the means over the runs' tails ("CMH_mean")."""
    c = {}
    for d in (-2, 0, 2, 4):
        r = records.get(f"m082_am1_d{d:+g}", {}).get(code)
        if r is not None and not math.isnan(r["scalars"].get(key, float("nan"))):
            c[d] = r["scalars"][key]
    out = {}
    pairs = {"secant_0_2": (0, 2), "secant_m2_0": (-2, 0), "central_m2_2": (-2, 2),
             "secant_0_4": (0, 4), "secant_m2_4": (-2, 4)}  # fmt: skip
    for key, (a, b) in pairs.items():
        if a in c and b in c:
            out[key] = (c[b] - c[a]) / math.radians(b - a)
    return out


def collect_logs(name: str, level: str, q: float) -> None:
    """Copy checkMesh's log and the gzipped solver log of a case folder into logs/."""
    d = case_dir(name, level, wake_growth=q)
    tag = f"{name}_{level}_q{q:g}"
    if (d / "log.checkMesh").is_file():
        with atomic_path(HERE / "logs" / f"checkMesh_{tag}.log") as tmp:
            shutil.copyfile(d / "log.checkMesh", tmp)
    for app in ("rhoSimpleFoam", "rhoPimpleFoam"):
        log = d / f"log.{app}"
        if log.is_file():
            with atomic_path(HERE / "logs" / f"log.{app}_{tag}.gz") as tmp:
                with open(log, "rb") as src, gzip.open(tmp, "wb") as dst:
                    shutil.copyfileobj(src, dst)


def plot_case(name: str, level: str, rec: dict) -> None:
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 8), sharex=True)
    styles = {"openfoam": ("OpenFOAM v1912 SA", "C0")}
    for k, code in enumerate(BUZZSIM_RUNS):
        styles[code] = ("buzzsim SA" if code == "buzzsim" else code, f"C{3 + k}")
    for code, (label, color) in styles.items():
        r = rec.get(code)
        if r is None:
            continue
        s = r["arrays"]
        for side, ls in ((1.0, "-"), (-1.0, "--")):
            k = np.flatnonzero(s["side"] == side)
            k = k[np.argsort(s["x"][k])]
            tag = "upper" if side > 0 else "lower"
            a1.plot(s["x"][k], -s["cp"][k], ls, color=color, lw=1.2, label=f"{label}, {tag}")
            a2.plot(s["x"][k], s["cf"][k] * side, ls, color=color, lw=1.2, label=f"{label}, {tag}")
    case = CASES[name]
    a1.set_ylabel("-Cp")
    a1.set_title(f"{case.airfoil}, M {case.mach}, alpha {case.alpha_deg:g}, delta "
                 f"{case.delta_deg:+g} deg, Re {case.reynolds:.3g}, {level} grid")  # fmt: skip
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    a2.axhline(0.0, color="k", lw=0.6)
    a2.set_ylabel("cf (> 0: attached, toward the TE)")
    a2.set_xlabel("x/c")
    a2.set_ylim(-0.003, 0.008)
    a2.grid(alpha=0.3)
    a2.axvline(0.75, color="gray", lw=0.6, ls=":")
    with atomic_path(HERE / f"cp_cf_{name}_{level}.png") as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_histories(level: str, records: dict) -> None:
    names = [n for n in records if "openfoam" in records[n]]
    if not names:
        return
    fig, axes = plt.subplots(len(names), 2, figsize=(11, 2.4 * len(names)), squeeze=False)
    for (ax_r, ax_c), name in zip(axes, names, strict=True):
        s = records[name]["openfoam"]["arrays"]
        for f in ("Ux", "Uy", "e", "p", "nuTilda"):
            ax_r.semilogy(s["residual_iteration"], s[f"residual_{f}"], lw=0.6, label=f)
        ax_r.set_title(f"{name}: OpenFOAM initial residuals", fontsize=8)
        ax_r.legend(fontsize=6, ncol=5)
        ax_c.plot(s["history_iteration"], s["history_CL"], lw=0.8, label="CL OpenFOAM")
        b = records[name].get("buzzsim")
        if b is not None and "pieces_iteration" in b["arrays"]:
            ax_c.plot(b["arrays"]["pieces_iteration"], b["arrays"]["pieces_CL"], "o-", ms=2,
                      lw=0.8, label="CL buzzsim (every 250 it.)")  # fmt: skip
        late = s["history_CL"][len(s["history_CL"]) // 20 :]
        lo, hi = float(np.min(late)), float(np.max(late))
        if b is not None and "pieces_CL" in b["arrays"]:
            lo, hi = min(lo, float(b["arrays"]["pieces_CL"].min())), max(hi, float(
                b["arrays"]["pieces_CL"].max()))  # fmt: skip
        pad = 0.1 * max(hi - lo, 0.01)
        ax_c.set_ylim(lo - pad, hi + pad)
        ax_c.legend(fontsize=6)
        ax_c.set_title(f"{name}: CL history", fontsize=8)
        ax_c.grid(alpha=0.3)
    fig.tight_layout()
    with atomic_path(HERE / f"history_{level}.png") as tmp:
        fig.savefig(tmp, dpi=100)
    plt.close(fig)


def fmt(v: float, p: int = 4) -> str:
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{p}f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--level", default="coarse")
    parser.add_argument("--tail", type=int, default=2000, help="iterations of the flatness")
    parser.add_argument("--wake-growth", type=float, default=1.0, help="the grids' q")
    parser.add_argument(
        "--of-time", action="append", default=[], metavar="CASE=TIME",
        help="take OpenFOAM's CASE at written time TIME (a run that diverged after it)",
    )  # fmt: skip
    args = parser.parse_args()
    tag = f"{args.level}_q{args.wake_growth:g}"
    cut = dict(item.split("=", 1) for item in args.of_time)
    records: dict[str, dict] = {}
    for name in CASES:
        rec = {}
        of = of_record(name, args.level, args.tail, args.wake_growth, cut.get(name))
        if of is not None:
            rec["openfoam"] = of
            collect_logs(name, args.level, args.wake_growth)
        for code in BUZZSIM_RUNS:
            bz = buzzsim_record(name, args.level, args.tail, args.wake_growth, code)
            if bz is not None:
                rec[code] = bz
        if rec:
            records[name] = rec
            plot_case(name, tag, rec)
    plot_histories(tag, records)
    rows = [
        "| case | code | CL | CD | C_MH | C_MH lower / upper side | shock up / low x/c | "
        "reversed flow up x/c | reversed flow low x/c | iterations | residual drop (orders) | "
        f"CL / C_MH range, last {args.tail} it. (mean C_MH) | wall s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, rec in records.items():
        for code, r in rec.items():
            s = r["scalars"]
            sep = []
            for side in ("upper", "lower"):
                on, end = s[f"sep_onset_{side}"], s[f"sep_end_{side}"]
                sep.append("none" if math.isnan(on) else f"{on:.3f} - {end:.3f}")
            if code == "openfoam":
                drop = "/".join(fmt(s[f"level_{f}"], 1) for f in ("Ux", "Uy", "e", "p", "nuTilda"))
                drop += " (log10 final Ux/Uy/e/p/nu~)"
                wall = f"{s['wall_exec_s']:.0f} cpu, {s['wall_clock_s']:.0f} clock"
            else:
                drop = f"{s['drop']:.2f} (density RMS)"
                wall = fmt(s["wall_s"], 0)
            rng = (f"{fmt(s.get('CL_range'), 4)} / {fmt(s.get('CMH_range'), 5)} "
                   f"(mean {fmt(s.get('CMH_mean'), 5)})")  # fmt: skip
            rows.append(
                f"| {name} | {code} | {s['CL']:.4f} | {s['CD']:.5f} | {s['CMH']:.5f} | "
                f"{s['CMH_lower']:.5f} / {s['CMH_upper']:.5f} | "
                f"{s['shock_upper']:.3f} / {s['shock_lower']:.3f} | {sep[0]} | {sep[1]} | "
                f"{s['iterations']} | {drop} | {rng} | {wall} |"
            )
    codes = ["openfoam", *BUZZSIM_RUNS]
    springs = {f"{code}, {key}": spring(records, code, key)
               for code in codes for key in ("CMH", "CMH_mean")}  # fmt: skip
    springs = {k: v for k, v in springs.items() if v}
    title = f"# OpenFOAM vs buzzsim, {args.level} RANS grid, wake spacing growth q = "
    lines = [f"{title}{args.wake_growth:g}", "", *rows, "",
             "Spring dC_MH/d delta per rad (M 0.82, alpha -1):", "",
             "| code | " + " | ".join(sorted({k for v in springs.values() for k in v})) + " |",
             "|---|" + "---|" * len({k for v in springs.values() for k in v})]  # fmt: skip
    keys = sorted({k for v in springs.values() for k in v})
    for code, sp in springs.items():
        lines.append(f"| {code} | " + " | ".join(fmt(sp.get(k, float("nan")), 4) for k in keys)
                     + " |")  # fmt: skip
    cuts = "".join(f" --of-time {k}={v}" for k, v in cut.items())
    lines += ["", f"Command: `python docs/validation/fidelity/compare.py --level {args.level} "
              f"--tail {args.tail} --wake-growth {args.wake_growth:g}{cuts}`"]  # fmt: skip
    with atomic_path(HERE / f"fidelity_{tag}.md") as tmp:
        tmp.write_text("\n".join(lines) + "\n")
    with atomic_path(HERE / f"fidelity_{tag}.h5") as tmp, h5py.File(tmp, "w") as f:
        settings = {"level": args.level, "tail": args.tail, "wake_growth": args.wake_growth,
                    "of_time": cut,
                    "cases": {n: CASES[n].__dict__ for n in records}}  # fmt: skip
        write_provenance(f, settings)
        for name, rec in records.items():
            for code, r in rec.items():
                g = f.create_group(f"{name}/{code.replace(' ', '_')}")
                for k, v in r["scalars"].items():
                    g.attrs[k] = v
                for k, v in r["arrays"].items():
                    g.create_dataset(k, data=np.asarray(v))
        for code, sp in springs.items():
            g = f.create_group(f"spring/{code.replace(', ', '_').replace(' ', '_')}")
            for k, v in sp.items():
                g.attrs[k] = v
    print("\n".join(lines))


if __name__ == "__main__":
    main()
