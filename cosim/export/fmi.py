"""FMI 2.0 pieces that the pythonfmu and the native FMU builds share: the SI unit table, the
UnitDefinitions element made from it, and `fmpy validate`.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from xml.etree import ElementTree as ET

#: Unit name -> SI base-unit exponents and factor (FMI 2.0 BaseUnit attributes).
UNITS: dict[str, dict[str, float]] = {
    "1": {},
    "rad": {"rad": 1},
    "deg": {"rad": 1, "factor": 0.017453292519943295},
    "rad/s": {"rad": 1, "s": -1},
    "s": {"s": 1},
    "Hz": {"s": -1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "kg.m2": {"kg": 1, "m": 2},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m/m": {"kg": 1, "m": 1, "s": -2},
    "1/rad": {"rad": -1},
    "s/rad": {"s": 1, "rad": -1},
}


#: Unit name -> (display unit, factor): angles are SI (rad) at the interface and shown in deg.
DISPLAY_UNITS: dict[str, tuple[str, float]] = {
    "rad": ("deg", 57.29577951308232),
    "rad/s": ("deg/s", 57.29577951308232),
}


def unit_definitions(used: Iterable[str]) -> ET.Element:
    """The FMI 2.0 ``UnitDefinitions`` element of the units ``used`` (each with its BaseUnit,
    and its `DISPLAY_UNITS` entry as a DisplayUnit: value in it = factor * value).

    Raises ValueError naming the units that `UNITS` does not define.
    """
    used = sorted(set(used))
    unknown = [u for u in used if u not in UNITS]
    if unknown:
        raise ValueError(f"units {unknown} have no definition: known {sorted(UNITS)}")
    units = ET.Element("UnitDefinitions")
    for name in used:
        unit = ET.SubElement(units, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {key: str(value) for key, value in UNITS[name].items()})
        if name in DISPLAY_UNITS:
            shown, factor = DISPLAY_UNITS[name]
            ET.SubElement(unit, "DisplayUnit", name=shown, factor=repr(factor))
    return units


def generation_tool() -> str:
    """The generationTool of the FMUs buzzsim writes: the generator and buzzsim's version."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"buzzsim {version('buzzsim')}"
    except PackageNotFoundError:  # run from a source tree that is not installed
        return "buzzsim (not installed)"


def validate(fmu: str | Path) -> list[str]:
    """Problems `fmpy validate` finds in an FMU (empty when valid)."""
    from fmpy.validation import validate_fmu

    return validate_fmu(str(fmu))
