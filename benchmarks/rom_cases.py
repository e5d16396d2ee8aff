"""The ROMs the FMU speed benchmarks time (`bench_cosim_rom_fmu.py`, `bench_native_rom.py`):
synthetic ones of chosen size, trained on a seeded NARX system, and the shipped default ROM.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def synthetic_rom(folder: Path, name: str, delays: int, local_models: int, members: int) -> Path:
    import rom

    u = rom.aprbs(14000, -0.2, 0.15, 5, 200, seed=1)
    y = np.zeros_like(u)
    for k in range(2, len(u)):
        y[k] = 1.6 * y[k - 1] - 0.7 * y[k - 2] - 0.05 * u[k] + 0.03 * u[k - 1] - 0.02 * u[k] ** 2
    model = rom.NfmMlpRom(
        input_delays=delays,
        output_delays=delays,
        max_local_models=local_models,
        n_monte_carlo=members,
        random_state=0,
    ).fit(u, y, sample_time=5e-4)
    path = folder / f"{name}.h5"
    model.save(path)
    return path


def shipped_rom() -> Path | None:
    """The default ROM shipped in rom/data (trained on CFD), if this checkout has it."""
    from rom.data import default_model_path
    from rom.errors import RomFileError

    try:
        return default_model_path()
    except RomFileError:
        return None
