"""Export a co-simulation configuration (TOML, `cosim.coupling.config`) as an SSP 1.0 package.

    export_ssp("examples/buzz_rom.toml", "buzz.ssp")      # buzzsim cosim export CONFIG -o buzz.ssp

The package (a zip) holds ``SystemStructure.ssd`` (one system: a component per FMU with its
connectors, the connections, the DefaultExperiment with the OSP annotation of the step that
libcosim and ecos read, ``osp:FixedStepAlgorithm baseStepSize``, and a buzzsim annotation with
the communication step and coupling scheme), ``resources/<name>.fmu``,
``resources/buzzsim_config.json`` (the TOML file's name, native or not) and, for every FMU with
parameters, ``resources/<name>.ssv`` (SSP parameter values, bound to the component). The SSD
and every .ssv are validated against the SSP 1.0 schemas shipped with fmpy.

FMUs: ``path = ...`` entries are copied; ``build = "rom"`` and ``build = "hinge"`` become the
native C FMUs (`cosim.export.native_rom`, `cosim.export.native_hinge`; ``native=False``: the
pythonfmu ones); other kinds are pythonfmu builds. The parameter values are bound in the .ssv files
and, for every FMU buzzsim builds, are also its parameters' start values, so an importer that
ignores parameter bindings (fmpy 0.3.32's `fmpy.ssp.simulate_ssp` does) still runs the same case.

Running it with fmpy: ``simulate_ssp("buzz.ssp", stop_time=0.5, step_size=5e-4)`` (give the
step: fmpy's default is stop_time / 100). fmpy steps every FMU with the inputs of the step's
start, as our master's Jacobi scheme does, with two differences (fmpy 0.3.32): it starts every
connection at 0 instead of the FMUs' initial outputs (so the first step sees delta = 0 and
C_MH = 0 where our master passes delta_start and the ROM's first C_MH), and it stamps the
values after the step from t_n with t_n (row n holds t_(n+1)). From the second step on the
schemes are the same; a tool that initializes connections from the outputs (as the SSP
standard intends) gives our master's Jacobi run.
"""

from __future__ import annotations

import io
import json
import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from solver.errors import ConfigError

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
BUZZSIM_NS = "https://buzzsim.invalid/ssp/experiment"
#: the annotation libcosim and ecos read for their fixed-step algorithm (libcosim matches the
#: element names with this prefix)
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
FMU_KINDS = {"input": "input", "output": "output", "parameter": "parameter"}
#: config resource key -> name inside a pythonfmu FMU's resources/ (cosim.coupling.config)
RESOURCE_NAMES = {"model": "rom_model.h5", "table": "table.csv"}

for _prefix, _uri in {**NS, "osp": OSP_NS}.items():
    ET.register_namespace(_prefix, _uri)


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _schema_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).resolve().parent / "ssp" / "schema"


def validate_xml(data: bytes, schema: str) -> list[str]:
    """Problems of an SSP XML document against one of fmpy's SSP 1.0 schemas."""
    from lxml import etree

    xsd = etree.XMLSchema(etree.parse(str(_schema_dir() / schema)))
    doc = etree.parse(io.BytesIO(data))
    if xsd.validate(doc):
        return []
    return [f"line {e.line}: {e.message}" for e in xsd.error_log]


def _fmu_for(entry, folder: Path, native: bool, compiler: str | None) -> Path:
    """The FMU file of one configuration entry (built into `folder` if needed)."""
    from cosim.export.fmu_build import build_fmu
    from cosim.export.native_hinge import build_native_hinge_fmu
    from cosim.export.native_rom import build_native_rom_fmu

    target = folder / f"{entry.name}.fmu"
    if entry.path is not None:
        if not Path(entry.path).is_file():
            raise ConfigError(f"[[fmu]] {entry.name}: file {str(entry.path)!r} does not exist")
        shutil.copyfile(entry.path, target)
        return target
    params = dict(entry.parameters)
    if native and entry.build == "rom":
        if "model" not in entry.resources:
            raise ConfigError(f"[[fmu]] {entry.name}: build = 'rom' needs model = 'rom.h5'")
        if params:
            raise ConfigError(f"[[fmu]] {entry.name}: the ROM FMU has no parameters")
        return build_native_rom_fmu(entry.resources["model"], target, compiler=compiler)
    if native and entry.build == "hinge":
        return build_native_hinge_fmu(target, parameters=params, compiler=compiler)
    resources = {RESOURCE_NAMES[key]: value for key, value in entry.resources.items()}
    return build_fmu(entry.build, target, parameters=params, resources=resources)


def _parameter_set(name: str, parameters: dict, variables: dict) -> bytes:
    """resources/<name>.ssv: the FMU's parameter values (names as in the FMU)."""
    root = ET.Element(_q("ssv", "ParameterSet"), version="1.0", name=name)
    params = ET.SubElement(root, _q("ssv", "Parameters"))
    for key, value in parameters.items():
        var = variables.get(key)
        if var is None or var.causality not in ("parameter", "input"):
            known = sorted(n for n, v in variables.items() if v.causality == "parameter")
            raise ConfigError(f"[[fmu]] {name}: no parameter {key!r}; it has {known}")
        p = ET.SubElement(params, _q("ssv", "Parameter"), name=key)
        if var.type == "String":
            ET.SubElement(p, _q("ssv", "String"), value=str(value))
        elif var.type == "Boolean":
            ET.SubElement(p, _q("ssv", "Boolean"), value="true" if value else "false")
        elif var.type == "Integer":
            ET.SubElement(p, _q("ssv", "Integer"), value=str(int(value)))
        else:
            attrs = {"value": repr(float(value))}
            if var.unit:
                attrs["unit"] = var.unit
            ET.SubElement(p, _q("ssv", "Real"), attrs)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def system_structure(config, descriptions: dict, parameter_files: dict[str, str]) -> bytes:
    """SystemStructure.ssd of the configuration (see the module docstring)."""
    from cosim.export.fmi import UNITS

    name = config.source.stem if config.source else "buzzsim"
    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name=name)
    system = ET.SubElement(
        root,
        _q("ssd", "System"),
        name=name,
        description="buzzsim co-simulation exported from its TOML configuration",
    )
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    used_units = set()
    for entry in config.fmus:
        md = descriptions[entry.name]
        comp = ET.SubElement(
            elements,
            _q("ssd", "Component"),
            name=entry.name,
            type="application/x-fmu-sharedlibrary",
            source=f"resources/{entry.name}.fmu",
        )
        connectors = ET.SubElement(comp, _q("ssd", "Connectors"))
        for v in md.modelVariables:
            if v.causality not in FMU_KINDS:
                continue
            node = ET.SubElement(
                connectors,
                _q("ssd", "Connector"),
                name=v.name,
                kind=FMU_KINDS[v.causality],
                description=v.description or "",
            )
            if v.type == "Real":
                attrs = {"unit": v.unit} if v.unit else {}
                ET.SubElement(node, _q("ssc", "Real"), attrs)
                used_units |= {v.unit} if v.unit else set()
            elif v.type in ("String", "Boolean", "Integer"):
                ET.SubElement(node, _q("ssc", v.type))
        if entry.name in parameter_files:
            bindings = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            ET.SubElement(
                bindings,
                _q("ssd", "ParameterBinding"),
                type="application/x-ssp-parameter-set",
                source=parameter_files[entry.name],
            )
    connections = ET.SubElement(system, _q("ssd", "Connections"))
    for c in config.connections:
        (sf, _, sv), (tf, _, tv) = c.source.partition("."), c.target.partition(".")
        ET.SubElement(
            connections,
            _q("ssd", "Connection"),
            startElement=sf,
            startConnector=sv,
            endElement=tf,
            endConnector=tv,
        )
    units = ET.SubElement(root, _q("ssd", "Units"))
    for unit in sorted(u for u in used_units if u in UNITS):
        ET.SubElement(
            ET.SubElement(units, _q("ssc", "Unit"), name=unit),
            _q("ssc", "BaseUnit"),
            {key: str(value) for key, value in UNITS[unit].items()},
        )
    opts = config.options
    experiment = ET.SubElement(
        root,
        _q("ssd", "DefaultExperiment"),
        startTime=repr(float(opts.t_start)),
        stopTime=repr(float(opts.t_end)),
    )
    osp = ET.SubElement(
        ET.SubElement(experiment, _q("ssd", "Annotations")),
        _q("ssc", "Annotation"),
        type="com.opensimulationplatform",
    )
    ET.SubElement(
        ET.SubElement(osp, f"{{{OSP_NS}}}Algorithm"),
        f"{{{OSP_NS}}}FixedStepAlgorithm",
        baseStepSize=repr(float(opts.step)),
    )
    annotations = ET.SubElement(root, _q("ssd", "Annotations"))
    note = ET.SubElement(annotations, _q("ssc", "Annotation"), type="org.buzzsim.experiment")
    ET.SubElement(
        note,
        f"{{{BUZZSIM_NS}}}Experiment",
        stepSize=repr(float(opts.step)),
        scheme=opts.scheme,
        fmpy=f"fmpy.ssp.simulation.simulate_ssp(ssp, stop_time={opts.t_end!r}, "
        f"step_size={opts.step!r})",
    )
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def export_ssp(
    config: str | Path,
    output: str | Path,
    *,
    native: bool = True,
    compiler: str | None = None,
) -> Path:
    """Write the SSP 1.0 package of a TOML co-simulation configuration; validate it.

    Parameters
    ----------
    config
        TOML configuration (`cosim.coupling.config`): FMUs, parameters, connections, [experiment].
    output
        The .ssp file to write.
    native
        Build the ROM and hinge FMUs as native C FMUs (no Python at run time); else pythonfmu.
    compiler
        C compiler for the native FMUs; default $CC, else gcc, else cc.

    Returns
    -------
    The path of the package. ConfigError or NativeBuildError name what is wrong.
    """
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    from cosim.coupling.config import load_config

    cfg = load_config(config)
    output = Path(output)
    if output.suffix != ".ssp":
        raise ConfigError(f"output {str(output)!r} must end in .ssp")
    with tempfile.TemporaryDirectory(prefix="buzzsim_ssp_") as tmp:
        folder = Path(tmp)
        fmus = {e.name: _fmu_for(e, folder, native, compiler) for e in cfg.fmus}
        descriptions = {n: read_model_description(str(p)) for n, p in fmus.items()}
        ssv = {}
        for entry in cfg.fmus:
            if entry.parameters:
                variables = {v.name: v for v in descriptions[entry.name].modelVariables}
                ssv[entry.name] = _parameter_set(entry.name, dict(entry.parameters), variables)
        files = {n: f"resources/{n}.ssv" for n in ssv}
        ssd = system_structure(cfg, descriptions, files)
        problems = validate_xml(ssd, "SystemStructureDescription.xsd")
        for name, data in ssv.items():
            problems += [
                f"{name}.ssv {p}" for p in validate_xml(data, "SystemStructureParameterValues.xsd")
            ]
        if problems:
            raise ConfigError("the SSP does not validate:\n  " + "\n  ".join(problems))
        output.parent.mkdir(parents=True, exist_ok=True)
        part = folder / "package.ssp"
        with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            for name, path in fmus.items():
                z.write(path, f"resources/{name}.fmu")
            for name, data in ssv.items():
                z.writestr(files[name], data)
            z.writestr(
                "resources/buzzsim_config.json",
                json.dumps({"config": cfg.source.name if cfg.source else None, "native": native}),
            )
        read_ssd(str(part), validate=True)  # fmpy reads it back
        shutil.move(part, output)
    return output
