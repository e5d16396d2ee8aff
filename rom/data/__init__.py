"""The shipped default ROM and the CFD forced-motion data it was trained on (package data).

    from rom.data import default_model_path
    model = rom.NfmMlpRom.load(default_model_path())

How the files were made (signal, grid, solver settings, training hyperparameters, commands) is
in ``rom/data/README.md`` and in each file's provenance attributes.
"""

from __future__ import annotations

from pathlib import Path

from rom.errors import RomFileError

DATA_DIR = Path(__file__).resolve().parent
#: the trained NFM-MLP ensemble (M 0.82, alpha -1 deg, delta within 1.3 +- 6 deg)
DEFAULT_MODEL = "buzzsim_default_rom.h5"
#: the forced-motion CFD histories it was trained on: chirps about the equilibrium, and steady
#: holds at six offsets from it (the slow static C_MH that a release from 4 deg starts from)
DEFAULT_TRAINING_DATA = ("cfd_chirp8l_m082.h5", "cfd_holds6_m082.h5")
#: its aerodynamic work per cycle against the CFD's on forced harmonic runs (`rom.stability`)
DEFAULT_STABILITY = "buzzsim_default_rom_stability.h5"
#: the paper's APRBS training CFD (+-12 deg) at M 0.82, the earlier default's data
APRBS_TRAINING_DATA = "cfd_aprbs_m082.h5"


def _shipped(name: str, what: str) -> Path:
    path = DATA_DIR / name
    if not path.is_file():
        raise RomFileError(
            f"the shipped {what} {path} is missing: this buzzsim has no default ROM yet. Train "
            "one on your own CFD data (`buzzsim cfd forced --signal aprbs.csv -o data.h5`, then "
            "`buzzsim rom train data.h5 -o rom.h5`) and pass it explicitly; see rom/data/README.md"
        )
    return path


def default_model_path() -> Path:
    """Path of the shipped default ROM (HDF5, `rom.NfmMlpRom.load`); RomFileError if absent."""
    return _shipped(DEFAULT_MODEL, "default ROM")


def default_training_data_paths() -> list[Path]:
    """Paths of the CFD histories (HDF5, group ``history``) the default ROM was trained on."""
    return [_shipped(name, "ROM training data") for name in DEFAULT_TRAINING_DATA]


def default_stability_path() -> Path:
    """Path of the default ROM's work-per-cycle table against its CFD (`rom.stability`)."""
    return _shipped(DEFAULT_STABILITY, "ROM stability table")
