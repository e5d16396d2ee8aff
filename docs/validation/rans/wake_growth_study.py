"""Does CfdConfig(wake_spacing_growth=q) pay as the RANS-SA default? The table of the steady
validations with a wake cut on q = 1 (the committed files and same-code reruns, tag _q1) and
q = 1.2 / 1.3 (tags _q1.2 / _q1.3), read from the results files of naca651213_cmh_sa.py,
rae2822_sa.py and naca0012_sa.py (run those first; missing files are skipped), written to
wake_growth_study_table.md next to this script.

    python docs/validation/rans/wake_growth_study.py
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
from steady_runs import read_record
from tables import write_table

HERE = Path(__file__).resolve().parent
LEVELS = ("coarse", "medium", "fine")
CASES = (
    ("NACA 65(1)-213 M 0.80 a 0", "naca651213_cmh_sa_{level}{tag}.h5", LEVELS),
    ("RAE 2822 M 0.734 a 2.54", "rae2822_sa_a2.54_{level}{tag}.h5", ("coarse", "medium")),
    ("NACA 0012 M 0.15 a 10", "naca0012_sa_a10_{level}{tag}.h5", ("coarse", "medium")),
)  # fmt: skip
TAGS = (("", "1"), ("_q1", "1 (rerun)"), ("_q1.2", "1.2"), ("_q1.3", "1.3"))


def first_reaching(history: np.ndarray, orders: float) -> str:
    """1-based iteration at which the residual has first dropped `orders` orders, '-' if never."""
    hit = np.nonzero(history <= history[0] * 10.0**-orders)[0]
    return str(int(hit[0]) + 1) if hit.size else "-"


def started_from_coarser(command: str, level: str, pieced: bool) -> bool:
    """Whether the run of `level` started from a coarser level's state, read from the command
    that made the file: --prolong-from given, or a level after the first of
    naca651213_cmh_sa.py --levels, which sequences them since it runs `steady_in_pieces`
    (`pieced`: the file holds that function's record; the earlier script did not sequence)."""
    words = command.split()
    if "--prolong-from" in words:
        return True
    if pieced and "naca651213_cmh_sa.py" in command and "--levels" in words:
        return words[words.index("--levels") + 1].split(",")[0] != level
    return False


def row(case: str, level: str, q: str, path: Path) -> str:
    """One table row from a results file."""
    with h5py.File(path, "r") as f:
        cl, cd, cmh = (float(f.attrs[k]) for k in ("CL", "CD", "CMH"))
        h = f["steady/residual"][...]
        command = str(f.attrs["command"])
    rec = read_record(path)
    sequenced = started_from_coarser(command, level, rec is not None)
    if rec is None:
        q += " (committed)"
    wall = f"{rec.wall_s:.0f} | {rec.seconds_per_iteration:.3f}" if rec else "- | -"
    last = np.log10(h[-min(1001, len(h))] / h[-1])
    start = "coarser level" if sequenced else "free stream"
    return (
        f"| {case} | {level} | {q} | {start} | {cl:.4f} | {cd:.5f} | {cmh:.5f} | "
        f"{np.log10(h[0] / h[-1]):.2f} | {last:.2f} | {first_reaching(h, 3.0)} | "
        f"{first_reaching(h, 4.0)} | {len(h)} | {wall} | {path.name} |"
    )


def main() -> None:
    rows = [
        "| case | level | q | start | CL | CD | C_MH | drop (orders) | drop in last 1000 "
        "| it. to 3 orders | it. to 4 orders | iterations | time s | s per it. | file |",
        "|" + "---|" * 15,
    ]
    for case, pattern, levels in CASES:
        for level in levels:
            for tag, q in TAGS:
                path = HERE / pattern.format(level=level, tag=tag)
                if path.is_file():
                    rows.append(row(case, level, q, path))
    text = write_table(
        HERE / "wake_growth_study_table.md",
        "Steady RANS-SA validations on CfdConfig(wake_spacing_growth=q)",
        rows,
        "CL, CD with skin friction; C_MH the pressure hinge moment about x/c = 0.75. 'drop': "
        "log10(first / last density-residual RMS); 'it. to n orders': first iteration with "
        "n orders of drop (from the start: a start from the coarser level's injected "
        "solution begins with a far smaller residual, so its drop is not comparable); time: "
        "wall time on the shared 2-core machine, 2-3 jobs at once ('-': the file predates "
        "the record, see its own table). The committed q = 1 RAE 2822 coarse file "
        "is from the opt-in implicit='line-fast' operator (rae2822_sa_convergence.md, run 4), "
        "all other rows from the default 'line'.",
    )
    print(text)


if __name__ == "__main__":
    main()
