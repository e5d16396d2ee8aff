"""Provenance attributes written into every HDF5 output (data sets, models, results).

DEVELOPERS.md: solver settings, grid, code version (git describe), date, command.
"""

from __future__ import annotations

import datetime as _dt
import json
import shlex
import subprocess
import sys
from collections.abc import Mapping
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any


@lru_cache(maxsize=1)
def code_version() -> str:
    """`git describe --always --dirty --tags` of the source tree, else the installed version."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--tags"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        return metadata.version("buzzsim")
    except metadata.PackageNotFoundError:
        return "unknown"


def provenance(settings: Mapping[str, Any] | None = None) -> dict[str, str]:
    """Attributes naming how an output was made.

    Parameters
    ----------
    settings
        The effective configuration (defaults included); stored as JSON under ``settings``.
    """
    attrs = {
        "code_version": code_version(),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "command": shlex.join(sys.argv),
        "python": sys.version.split()[0],
    }
    if settings is not None:
        attrs["settings"] = json.dumps(settings, default=str, sort_keys=True)
    return attrs


def write_provenance(h5obj: Any, settings: Mapping[str, Any] | None = None) -> None:
    """Write :func:`provenance` into the attributes of an h5py File or Group."""
    for key, value in provenance(settings).items():
        h5obj.attrs[key] = value
