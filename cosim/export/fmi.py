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


def unit_definitions(used: Iterable[str]) -> ET.Element:
    """The FMI 2.0 ``UnitDefinitions`` element of the units ``used`` (each with its BaseUnit).

    Raises ValueError naming the units that `UNITS` does not define.
    """
    used = sorted(set(used))
    unknown = [u for u in used if u not in UNITS]
    if unknown:
        raise ValueError(f"units {unknown} have no definition: known {sorted(UNITS)}")
    units = ET.Element("UnitDefinitions")
    for name in used:
        ET.SubElement(
            ET.SubElement(units, "Unit", name=name),
            "BaseUnit",
            {key: str(value) for key, value in UNITS[name].items()},
        )
    return units


def validate(fmu: str | Path) -> list[str]:
    """Problems `fmpy validate` finds in an FMU (empty when valid)."""
    from fmpy.validation import validate_fmu

    return validate_fmu(str(fmu))
