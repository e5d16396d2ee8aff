"""The table of an FMU's variables that `buzzsim fmu build` and `buzzsim fmu validate` print."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def print_variables(console: Any, path: Path) -> None:
    """Print name, causality, start, unit and description of every variable of the FMU at
    ``path``, and its DefaultExperiment, on a rich ``console``."""
    from fmpy import read_model_description
    from rich.table import Table

    md = read_model_description(str(path))
    table = Table(title=f"{md.modelName} ({path.name})")
    for column in ("name", "causality", "start", "unit", "description"):
        table.add_column(column)
    for v in md.modelVariables:
        table.add_row(
            v.name,
            v.causality,
            "" if v.start is None else str(v.start),
            v.unit or "",
            v.description or "",
        )
    console.print(table)
    if md.defaultExperiment is not None:
        e = md.defaultExperiment
        console.print(
            f"DefaultExperiment: start {e.startTime} s, stop {e.stopTime} s, step {e.stepSize} s"
        )
