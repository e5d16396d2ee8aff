"""Member-by-member training checkpoints: an interrupted `fit` (Ctrl-C, crash) resumes with
the members it had finished.

The file holds one group per finished member (``member_<j>``: the NFM and MLP arrays of
:class:`rom.ensemble.RomMember`) and the attribute ``key``, a SHA-256 over the training data
and the hyperparameters that shape the members; a checkpoint with another key is ignored and
rewritten, so a resumed model is the same bit for bit as an uninterrupted one.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from rom.ensemble import RomMember
from rom.lolimot import NfmParams
from rom.mlp import MlpParams
from solver.files import atomic_path

_NFM = ("centers", "sigmas", "weights", "val_losses")
_MLP = ("w1", "b1", "w2", "b2", "w3", "b3", "in_off", "in_sc", "out_off", "out_sc", "epochs",
        "val_mse")  # fmt: skip


def training_key(us: list[np.ndarray], ys: list[np.ndarray], params: dict[str, Any]) -> str:
    """SHA-256 of the experiments and the hyperparameters (n_jobs excluded: it changes
    nothing)."""
    h = hashlib.sha256()
    for arr in (*us, *ys):
        h.update(np.ascontiguousarray(arr, dtype=float).tobytes())
        h.update(b"|")
    kept = {k: v for k, v in params.items() if k != "n_jobs"}
    h.update(json.dumps(kept, sort_keys=True, default=str).encode())
    return h.hexdigest()


def load_members(path: Path, key: str) -> dict[int, RomMember]:
    """Finished members {index: member} of a checkpoint with this key ({} if none)."""
    if not path.is_file():
        return {}
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("key") != key:
                return {}
            members = {}
            for name, g in f.items():
                nfm = NfmParams(*(np.asarray(g[n][()]) for n in _NFM))
                mlp = None
                if "mlp" in g:
                    vals = [g["mlp"][n][()] for n in _MLP]
                    mlp = MlpParams(*(v if np.ndim(v) else v.item() for v in vals))
                members[int(name.split("_")[1])] = RomMember(nfm, mlp)
            return members
    except (OSError, KeyError, ValueError):
        return {}


def save_member(path: Path, key: str, index: int, member: RomMember) -> None:
    """Add a finished member (a new file if the key differs): the members so far are copied
    into a temporary file, the new one added, and the file renamed into place, so a crash
    while writing keeps the previous checkpoint."""
    keep = path.is_file() and load_key(path) == key
    with atomic_path(path) as tmp:
        if keep:
            shutil.copyfile(path, tmp)
        _add_member(tmp, "a" if keep else "w", key, index, member)


def _add_member(path: Path, mode: str, key: str, index: int, member: RomMember) -> None:
    with h5py.File(path, mode) as f:
        f.attrs["key"] = key
        name = f"member_{index}"
        if name in f:
            del f[name]
        g = f.create_group(name)
        for n in _NFM:
            g[n] = getattr(member.nfm, n)
        if member.mlp is not None:
            gm = g.create_group("mlp")
            for n in _MLP:
                gm[n] = getattr(member.mlp, n)


def load_key(path: Path) -> str | None:
    """The key of a checkpoint file, None if it is unreadable."""
    try:
        with h5py.File(path, "r") as f:
            return f.attrs.get("key")
    except OSError:
        return None
