"""Ship the reproduce pipeline's trained ROM and its CFD training data as buzzsim's defaults.

    python3 scripts/ship_default_rom.py runs/paper

Reads the finished ``cfd_training``, ``rom`` and ``rom_training_fit`` stages of the pipeline
under the given folder (the default `PaperStudy`, or the sizes given as options) and writes

* rom/data/cfd_aprbs_m082.h5: group ``history`` (t, delta, CMH, CL, CD, CM, sub-iterations,
  residual drops; gzip) with the stage's provenance, CFD configuration and solver fingerprint;
* rom/data/buzzsim_default_rom.h5: the model file (`rom.NfmMlpRom.save` layout), plus its
  training record (`rom.validity`: the data it was trained on with its SHA-256, Mach, alpha,
  Re, the delta range and the guard ``training_delta_max`` (rad), the training fit factor).

It checks that the shipped model loads and simulates the training signal exactly as the
pipeline's model does.

    python3 scripts/ship_default_rom.py --record-only

rewrites only the training record of the shipped model (from the shipped training data), for
a model shipped before the record had all its entries.
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import h5py
import numpy as np

from cosim.study.paper_study import PaperStudy, paper_pipeline
from cosim.study.reproduce_stages import model_path
from rom.data import DATA_DIR, DEFAULT_MODEL, DEFAULT_TRAINING_DATA

PROVENANCE = ("code_version", "date", "command", "python", "solver_fingerprint", "key", "stage")


def _copy_tree(src: h5py.Group, dst: h5py.Group) -> None:
    for key, value in src.attrs.items():
        dst.attrs[key] = value
    for name, item in src.items():
        if isinstance(item, h5py.Group):
            _copy_tree(item, dst.create_group(name))
        elif item.shape == ():
            dst.create_dataset(name, data=item[()])
        else:
            dst.create_dataset(name, data=item[()], compression="gzip", shuffle=True)
            for key, value in item.attrs.items():
                dst[name].attrs[key] = value


def write_record(model_file: Path, data_file: Path, fit: float) -> None:
    """The training record (`rom.validity`) of the shipped model, from the shipped data; the
    pipeline's CFD settings do not name the Reynolds number: it ran at CfdConfig's default."""
    from rom.validity import training_record
    from rom.workflows import read_history
    from solver.files import atomic_path
    from solver.stepper import CfdConfig

    history = read_history(data_file)
    cfd = {"reynolds": CfdConfig().reynolds, **history.cfd}
    record = training_record([data_file], [history.delta], history.sample_time, [fit], [cfd])
    with atomic_path(model_file) as tmp:
        shutil.copyfile(model_file, tmp)
        with h5py.File(tmp, "a") as dst:
            dst.attrs.update(record.attrs())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("root", type=Path, nargs="?", help="the pipeline folder (-o of reproduce)")
    parser.add_argument("--train-steps", type=int, default=PaperStudy().train_steps)
    parser.add_argument("--grid", default=PaperStudy().grid)
    parser.add_argument("--record-only", action="store_true", help="rewrite the record only")
    args = parser.parse_args()
    data_out, model_out = DATA_DIR / DEFAULT_TRAINING_DATA, DATA_DIR / DEFAULT_MODEL
    if args.record_only:
        fit = float(h5py.File(model_out).attrs["training_fit_factor_CMH"])
        write_record(model_out, data_out, fit)
        print(f"wrote the training record of {model_out}")
        return
    if args.root is None:
        parser.error("give the pipeline folder, or --record-only")
    study = PaperStudy(train_steps=args.train_steps, grid=args.grid)
    pipe = paper_pipeline(study, args.root)
    for name in ("cfd_training", "rom", "rom_training_fit"):
        if not pipe.is_done(name):
            raise SystemExit(f"stage {name} is not finished under {args.root}")
    with h5py.File(pipe.output_path("cfd_training")) as src, h5py.File(data_out, "w") as dst:
        for key in PROVENANCE:
            if key in src.attrs:
                dst.attrs[f"source_{key}"] = src.attrs[key]
        params = json.loads(src.attrs["parameters"])
        params.pop("delta")  # the signal itself is history/delta
        dst.attrs["source_parameters"] = json.dumps(params, sort_keys=True)
        dst.attrs["study"] = json.dumps(study.as_dict(), sort_keys=True)
        dst.attrs["description"] = (
            "buzzsim forced-motion CFD (2D Euler, coarse grid), NACA 65(1)-213, M 0.82, "
            "alpha -1 deg, APRBS deflection within +-12 deg: the training data of the default "
            "ROM (see rom/data/README.md)"
        )
        _copy_tree(src["history"], dst.create_group("history"))
    model_src = model_path(pipe.output_path("rom"))
    shutil.copyfile(model_src, model_out)
    with h5py.File(model_out, "a") as dst:
        dst.attrs["rom_stage_key"] = str(h5py.File(pipe.output_path("rom")).attrs["key"])
    fit = dict(h5py.File(pipe.output_path("rom_training_fit")).attrs)
    write_record(model_out, data_out, float(fit["fit_factor_CMH"]))
    from rom import NfmMlpRom

    delta = h5py.File(data_out)["history/delta"][()]
    shipped = NfmMlpRom.load(model_out).simulate(delta)
    original = NfmMlpRom.load(model_src).simulate(delta)
    np.testing.assert_array_equal(shipped, original)
    for path in (data_out, model_out):
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")


if __name__ == "__main__":
    main()
