"""Build the buzzsim FMUs: pythonfmu packs a slave script, we patch and validate the result.

    build_fmu("hinge", "hinge.fmu", parameters={"I_H": 0.554})

1. pythonfmu 0.7 `FmuBuilder.build_FMU` packs `fmu_sources/<script>` with the files it needs in
   `resources/` (`parameters.json` with the start values, the ROM's HDF5 model, a signal table).
2. `patch_model_description` adds what pythonfmu does not write: the UnitDefinitions of the
   SI units the variables declare (SI base-unit exponents, deg as the display unit of rad),
   ModelStructure/InitialUnknowns (every output is calculated at initialization) and a GUID
   that is a hash of the FMU's files (pythonfmu writes a time-based uuid1). The outputs'
   dependencies (direct feedthrough) come from the slave (`BuzzSlave.feedthrough`).
3. On Linux the status layer (`cosim.export.pythonfmu_shim`, compiled with the system C
   compiler) goes in front of pythonfmu's linux64 library: strict FMI statuses.
4. `fmpy.validate_fmu` must report no problem, else `FmuBuildError` lists them.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from cosim.export.fmi import DISPLAY_UNITS, generation_tool, unit_definitions, validate
from solver.errors import ConfigError

FMU_SOURCES_DIR = Path(__file__).resolve().parents[2] / "fmu_sources"

#: FMU kind -> slave script in fmu_sources/ (unique module names: issue 5).
FMU_SCRIPTS: dict[str, str] = {
    "hinge": "buzzsim_hinge_fmu.py",
    "signal": "buzzsim_signal_fmu.py",
    "linear-aero": "buzzsim_linear_aero_fmu.py",
    "rom": "buzzsim_rom_fmu.py",
    "cfd": "buzzsim_cfd_fmu.py",
}

#: FMI 2.0 schema order of the children of fmiModelDescription.
_ELEMENT_ORDER = (
    "CoSimulation",
    "UnitDefinitions",
    "TypeDefinitions",
    "LogCategories",
    "DefaultExperiment",
    "VendorAnnotations",
    "ModelVariables",
    "ModelStructure",
)


#: the module the slave scripts import buzzsim through (shipped in resources/, no buzzsim import)
REQUIREMENT_MODULE = "buzzsim_requirement.py"


def requirement() -> str:
    """The pip requirement of the buzzsim that builds the FMUs (``buzzsim==<version>``)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"buzzsim=={version('buzzsim')}"
    except PackageNotFoundError:
        return "buzzsim"


class FmuBuildError(RuntimeError):
    """Building or validating an FMU failed; the message lists the problems."""


def patch_model_description(xml_text: bytes, guid: str | None = None) -> bytes:
    """Add UnitDefinitions (with display units), ModelStructure/InitialUnknowns, our
    generationTool and, if given, the content-based `guid` to a pythonfmu description."""
    root = ET.fromstring(xml_text)
    variables = root.find("ModelVariables").findall("ScalarVariable")
    if guid is not None:
        root.set("guid", "{" + guid + "}")
    root.set("generationTool", f"{generation_tool()} with {root.get('generationTool')}")
    for v in variables:
        real = v.find("Real")
        if real is not None and real.get("unit") in DISPLAY_UNITS:
            real.set("displayUnit", DISPLAY_UNITS[real.get("unit")][0])

    used = {r.get("unit") for v in variables if (r := v.find("Real")) is not None} - {None}
    try:
        units = unit_definitions(used)
    except ValueError as exc:
        raise FmuBuildError(str(exc)) from None
    if used:
        root.append(units)

    structure = root.find("ModelStructure")
    for node in structure.findall("InitialUnknowns"):
        structure.remove(node)
    initial = [
        i + 1
        for i, v in enumerate(variables)
        if v.get("causality") == "output" and v.get("initial") in ("calculated", "approx")
    ]
    if initial:
        node = ET.SubElement(structure, "InitialUnknowns")
        for index in initial:
            ET.SubElement(node, "Unknown", index=str(index))

    children = sorted(root, key=lambda e: _ELEMENT_ORDER.index(e.tag))
    for child in list(root):
        root.remove(child)
    root.extend(children)
    ET.indent(root, space="\t")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _rewrite_model_description(fmu: Path) -> None:
    """Patch the description; the GUID is a hash of every other file of the FMU (script,
    resources, binaries), so a rebuild of the same model gives the same GUID."""
    from cosim.export.native_build import content_guid

    with zipfile.ZipFile(fmu) as zin:
        entries = {info.filename: zin.read(info) for info in zin.infolist()}
    parts = [
        name.encode() + data for name, data in sorted(entries.items())
        if name != "modelDescription.xml"
    ]
    entries["modelDescription.xml"] = patch_model_description(
        entries["modelDescription.xml"], content_guid(*parts)
    )
    tmp = fmu.with_suffix(".fmu.part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zout:
        for name, data in entries.items():
            zout.writestr(name, data)
    tmp.replace(fmu)


def build_fmu(
    kind: str,
    output: str | Path,
    *,
    parameters: Mapping[str, Any] | None = None,
    resources: Mapping[str, str | Path] | None = None,
    check: bool = True,
) -> Path:
    """Build, patch and validate one buzzsim FMU.

    Parameters
    ----------
    kind
        One of `FMU_SCRIPTS`: "hinge", "signal", "linear-aero", "rom", "cfd".
    output
        Path of the .fmu file to write (folders are created).
    parameters
        Start values of the FMU's parameters (name -> value), stored in
        ``resources/parameters.json``.
    resources
        Extra files to embed: name in ``resources/`` -> path here (e.g. the ROM model).
    check
        Run `fmpy validate` and raise FmuBuildError on any problem.

    Returns
    -------
    The path of the FMU.
    """
    import pythonfmu
    from pythonfmu import FmuBuilder

    binaries = Path(pythonfmu.__file__).parent / "resources" / "binaries"
    if not binaries.is_dir():
        raise FmuBuildError(
            f"pythonfmu at {pythonfmu.__file__} has no binaries: this process imported the copy "
            "embedded in an FMU; build FMUs in a process that imports pythonfmu first"
        )
    if kind not in FMU_SCRIPTS:
        raise ConfigError(f"FMU kind {kind!r} is not known: choose one of {sorted(FMU_SCRIPTS)}")
    script = FMU_SOURCES_DIR / FMU_SCRIPTS[kind]
    output = Path(output)
    if output.suffix != ".fmu":
        raise ConfigError(f"output {str(output)!r} must end in .fmu")
    output.parent.mkdir(parents=True, exist_ok=True)
    saved_path = list(sys.path)
    with tempfile.TemporaryDirectory(prefix="buzzsim_fmu_") as tmp:
        files = [FMU_SOURCES_DIR / REQUIREMENT_MODULE]
        params = Path(tmp) / "parameters.json"
        params.write_text(json.dumps(dict(parameters or {}), indent=1, sort_keys=True))
        files.append(params)
        needs = Path(tmp) / "requirements.txt"  # what the host's Python needs (buzzsim_requirement)
        needs.write_text(requirement() + "\n")
        files.append(needs)
        for name, source in (resources or {}).items():
            if not Path(source).is_file():
                raise ConfigError(f"resource {name!r}: file {str(source)!r} does not exist")
            target = Path(tmp) / name
            shutil.copyfile(source, target)
            files.append(target)
        try:
            built = FmuBuilder.build_FMU(
                script,
                dest=output,
                project_files=files,
                canGetAndSetFMUstate=True,
                canSerializeFMUstate=True,
            )
        except Exception as exc:  # pythonfmu raises bare Exceptions; name the FMU
            raise FmuBuildError(f"building the {kind} FMU failed: {exc}") from exc
        finally:
            sys.path[:] = saved_path
    built = Path(built)
    _rewrite_model_description(built)
    if sys.platform.startswith("linux"):
        from cosim.export.native_build import NativeBuildError
        from cosim.export.pythonfmu_shim import add_status_layer

        try:
            add_status_layer(built)
        except NativeBuildError as exc:
            raise FmuBuildError(f"the {kind} FMU's status layer: {exc}") from exc
    if check:
        problems = validate(built)
        if problems:
            raise FmuBuildError(f"{built} fails fmpy validate:\n  " + "\n  ".join(problems))
    return built
