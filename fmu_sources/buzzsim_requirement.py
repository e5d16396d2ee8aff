"""What a buzzsim pythonfmu FMU needs in the host's Python, said when it is missing.

The FMU scripts run buzzsim's own Python code (packages ``fmu_sources``, ``rom``, ``cosim``,
``solver``) in the interpreter of the host that loads the FMU. This module has no buzzsim
import: `cosim.export.fmu_build` ships it in the FMU's ``resources/`` with
``requirements.txt`` (the buzzsim version that built the FMU), and the scripts import
buzzsim inside `require_buzzsim`, so a host Python without buzzsim gets an ImportError that says
exactly what to install instead of "No module named 'rom'".
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

REQUIREMENTS_FILE = "requirements.txt"


@contextmanager
def require_buzzsim() -> Iterator[None]:
    """Run buzzsim imports; a missing module becomes an ImportError naming what to install."""
    try:
        yield
    except ImportError as exc:
        needs = Path(__file__).with_name(REQUIREMENTS_FILE)
        wanted = needs.read_text().split() if needs.is_file() else ["buzzsim"]
        raise ImportError(
            f"this buzzsim FMU runs buzzsim's Python code in the host's Python "
            f"({sys.executable}), which lacks it ({exc}). Install it there: "
            f"{sys.executable} -m pip install {' '.join(wanted)} (from the buzzsim source: "
            f"pip install /path/to/buzzsim), or use the native FMU, which needs no Python "
            "(buzzsim fmu build rom --native, buzzsim fmu build hinge --native)"
        ) from exc
