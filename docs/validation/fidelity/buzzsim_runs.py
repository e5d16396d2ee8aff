"""buzzsim's steady RANS-SA on the grids of the OpenFOAM cases (`of_case.CASES`), for the
side-by-side comparison: the NACA 65(1)-213 M 0.82, alpha -1 aileron sweep (new runs here) on
the rans-sa defaults (`CfdConfig(model="rans-sa")`: line-implicit, CFL 1 -> 20, wake spacing
growth q = 1.3), in resumable pieces of `--piece` iterations
(docs/validation/rans/steady_runs.py), with CL / CD / CMH after every piece kept in
buzzsim_<case>_<level>.pieces.json so their flatness can be shown. The M 0.80 and NACA 0012 cases
reuse docs/validation/rans/ (naca651213_cmh_sa_coarse_q1.3.h5, naca0012_sa_a10_coarse_q1.3.h5:
same code path, same grids).

    NUMBA_NUM_THREADS=1 python docs/validation/fidelity/buzzsim_runs.py [--cases m082_am1_d+0,...]
        [--level coarse] [--iters 5000] [--piece 250] [--wake-growth 1] [--sa-variant sa-noft2]

--sa-variant runs one of the SA variants of `solver.turbulence` (issue 15 item 4), --limiter
another MUSCL limiter (`solver.reconstruction`); the files carry their names.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "rans"))
sys.path.insert(0, str(HERE))

from of_case import CASES  # noqa: E402
from steady_runs import steady_in_pieces  # noqa: E402


def output(
    name: str, level: str, wake_growth: float = 1.0, sa_variant: str = "sa",
    limiter: str = "van_albada",
) -> Path:  # fmt: skip
    """The run file; an SA variant or a limiter other than the defaults is named in it."""
    variant = "" if sa_variant == "sa" else f"_{sa_variant}"
    variant += "" if limiter == "van_albada" else f"_{limiter}"
    return HERE / f"buzzsim_{name}_{level}_q{wake_growth:g}{variant}.h5"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    m082 = [n for n in CASES if n.startswith("m082")]
    parser.add_argument("--cases", default=",".join(m082))
    parser.add_argument("--level", default="coarse")
    parser.add_argument("--iters", type=int, default=5000)
    parser.add_argument("--piece", type=int, default=250)
    parser.add_argument("--wake-growth", type=float, default=1.0, help="the grid's q")
    parser.add_argument(
        "--sa-variant", default="sa", help="SA variant (solver.turbulence.SA_VARIANTS)"
    )
    parser.add_argument("--limiter", default="van_albada", help="MUSCL limiter")
    args = parser.parse_args()
    for name in args.cases.split(","):
        cfg = dataclasses.replace(
            CASES[name].config(args.level, args.wake_growth), implicit="line", cfl_start=1.0,
            cfl_max=20.0, cfl_growth=1.05, steady_max_iter=args.iters, steady_drop=8.0,
            sa_variant=args.sa_variant, limiter=args.limiter,
        )  # fmt: skip
        out = output(name, args.level, args.wake_growth, args.sa_variant, args.limiter)
        pieces_file = out.with_suffix(".pieces.json")
        pieces = json.loads(pieces_file.read_text()) if pieces_file.is_file() else []

        def log(msg: str, pieces: list = pieces, pieces_file: Path = pieces_file) -> None:
            print(msg, flush=True)
            if ": iteration " in msg:  # "<file>: iteration N, drop D orders, CL c, CMH m, T s"
                parts = msg.split(": iteration ", 1)[1].replace(",", "").split()
                pieces.append({"iteration": int(parts[0]), "drop": float(parts[2]),
                               "CL": float(parts[5]), "CMH": float(parts[7])})  # fmt: skip
                tmp = pieces_file.with_name(pieces_file.name + ".tmp")
                tmp.write_text(json.dumps(pieces, indent=1))
                os.replace(tmp, pieces_file)

        steady_in_pieces(cfg, out, piece=args.piece, log=log)


if __name__ == "__main__":
    main()
