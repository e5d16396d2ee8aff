"""SSP export: the package validates against fmpy's SSP 1.0 schemas, carries the FMUs,
connections and parameter values of the TOML configuration, and `fmpy.ssp.simulate_ssp`
runs it to our master's Jacobi result (exactly where the coupled values start at 0, which is
where fmpy 0.3.32 starts every connection; see `cosim.coupling.ssp_export`)."""

import zipfile

import numpy as np
import pytest
from native_tiny_rom import SAMPLE_TIME as DT
from native_tiny_rom import train_tiny_rom

from cosim.coupling.config import load_config
from cosim.coupling.fmu_instance import FmuInstance
from cosim.coupling.master import cosimulate
from cosim.coupling.ssp_export import export_ssp, validate_xml
from solver.errors import ConfigError

ROM_CASE = """
[experiment]
t_end = 0.2
step = 5e-4
scheme = "jacobi"

[[fmu]]
name = "hinge"
build = "hinge"
[fmu.parameters]
I_H = 0.554
delta_start = 0.0698
q_inf = 47.5e3

[[fmu]]
name = "aero"
build = "rom"
model = "rom.h5"

[[connection]]
from = "hinge.delta"
to = "aero.delta"

[[connection]]
from = "aero.C_MH"
to = "hinge.C_MH"
"""

# released from delta = 0 with a rate: every coupled value starts at exactly 0
KICK_CASE = """
[experiment]
t_end = 0.3
step = 5e-4
scheme = "jacobi"

[[fmu]]
name = "hinge"
build = "hinge"
[fmu.parameters]
I_H = 0.554
delta_dot_start = 2.0
q_inf = 47.5e3

[[fmu]]
name = "aero"
build = "linear-aero"
[fmu.parameters]
a = 0.05
b = 0.0

[[connection]]
from = "hinge.delta"
to = "aero.delta"

[[connection]]
from = "aero.C_MH"
to = "hinge.C_MH"
"""


@pytest.fixture(scope="module")
def cases(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ssp")
    train_tiny_rom(folder / "rom.h5")
    out = {}
    for name, text in (("rom", ROM_CASE), ("kick", KICK_CASE)):
        config = folder / f"{name}.toml"
        config.write_text(text)
        out[name] = (config, export_ssp(config, folder / f"{name}.ssp"))
    return out


def _master(config):
    cfg = load_config(config)
    return cosimulate(cfg.fmu_specs(), cfg.connections, cfg.options)


def test_the_package_validates_against_the_ssp_schemas(cases) -> None:
    from fmpy.ssp.ssd import read_ssd

    _, ssp = cases["rom"]
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        ssd = z.read("SystemStructure.ssd")
        ssv = z.read("resources/hinge.ssv")
    assert {"resources/hinge.fmu", "resources/aero.fmu", "resources/hinge.ssv"} <= names
    assert validate_xml(ssd, "SystemStructureDescription.xsd") == []
    assert validate_xml(ssv, "SystemStructureParameterValues.xsd") == []
    # a broken document is caught by the same check
    assert validate_xml(
        ssd.replace(b'kind="input"', b'kind="sideways"'), "SystemStructureDescription.xsd"
    )
    system = read_ssd(str(ssp)).system
    assert [c.name for c in system.elements] == ["hinge", "aero"]
    links = {
        (c.startElement, c.startConnector, c.endElement, c.endConnector) for c in system.connections
    }
    assert links == {("hinge", "delta", "aero", "delta"), ("aero", "C_MH", "hinge", "C_MH")}
    params = system.elements[0].parameterBindings[0].parameterValues[0].parameters
    assert {p.name: float(p.value) for p in params} == {
        "I_H": 0.554,
        "delta_start": 0.0698,
        "q_inf": 47.5e3,
    }


def test_the_exported_fmus_are_native_and_carry_the_parameter_values(cases, tmp_path) -> None:
    from fmpy import read_model_description

    _, ssp = cases["rom"]
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp_path)
    hinge = read_model_description(str(tmp_path / "resources" / "hinge.fmu"))
    aero = read_model_description(str(tmp_path / "resources" / "aero.fmu"))
    assert not hinge.coSimulation.needsExecutionTool and not aero.coSimulation.needsExecutionTool
    starts = {v.name: float(v.start) for v in hinge.modelVariables if v.causality == "parameter"}
    assert starts["delta_start"] == 0.0698 and starts["q_inf"] == 47.5e3


def test_simulate_ssp_equals_the_master_jacobi_run(cases) -> None:
    from fmpy.ssp.simulation import simulate_ssp

    config, ssp = cases["kick"]
    result = simulate_ssp(str(ssp), stop_time=0.3, step_size=DT)
    master = _master(config)
    assert master.status == "completed"
    n = len(result)
    assert n == len(master.time) - 1  # fmpy: row k holds the values at t_(k+1)
    for name in ("hinge.delta", "hinge.delta_dot", "aero.C_MH"):
        ref = master[name][1 : n + 1]
        np.testing.assert_allclose(result[name], ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    assert np.ptp(result["hinge.delta"]) > 0.01


def test_simulate_ssp_runs_the_rom_buzz_loop_as_fmpy_couples_it(cases, tmp_path) -> None:
    """fmpy starts the connections at 0: reproduce that with the exported FMUs by hand, then
    check the ROM loop of simulate_ssp against it (the master passes delta_start and the
    first C_MH into the first step instead, so it differs there)."""
    from fmpy.ssp.simulation import simulate_ssp

    config, ssp = cases["rom"]
    result = simulate_ssp(str(ssp), stop_time=0.2, step_size=DT)
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp_path)
    with (
        FmuInstance(tmp_path / "resources" / "hinge.fmu", "hinge") as hinge,
        FmuInstance(tmp_path / "resources" / "aero.fmu", "aero") as aero,
    ):
        hinge.initialize(0.0)
        aero.initialize(0.0)
        delta, c_mh, rows = 0.0, 0.0, []
        for n in range(len(result)):
            hinge.set_scalar(hinge.vr("C_MH"), c_mh)
            aero.set_scalar(aero.vr("delta"), delta)
            hinge.do_step(n * DT, DT)
            aero.do_step(n * DT, DT)
            delta, c_mh = hinge.get_scalar(hinge.vr("delta")), aero.get_scalar(aero.vr("C_MH"))
            rows.append((delta, c_mh))
    rows = np.array(rows)
    np.testing.assert_allclose(result["hinge.delta"], rows[:, 0], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(result["aero.C_MH"], rows[:, 1], rtol=1e-12, atol=1e-15)
    master = _master(config)
    first = abs(result["aero.C_MH"][0] - master["aero.C_MH"][1])
    assert first > 1e-4  # the zero start is visible, as documented


def test_bad_configurations_are_clear_errors(cases, tmp_path) -> None:
    config, _ = cases["rom"]
    with pytest.raises(ConfigError, match=r"must end in \.ssp"):
        export_ssp(config, tmp_path / "x.zip")
    bad = tmp_path / "bad.toml"
    bad.write_text(ROM_CASE.replace("q_inf = 47.5e3", "q_infinity = 47.5e3"))
    (tmp_path / "rom.h5").write_bytes((config.parent / "rom.h5").read_bytes())
    with pytest.raises(ConfigError, match="q_infinity"):
        export_ssp(bad, tmp_path / "x.ssp")


def test_the_step_is_in_the_osp_annotation_and_no_local_path_is_recorded(cases) -> None:
    import json
    from xml.etree import ElementTree as ET

    from cosim.coupling.ssp_export import NS, OSP_NS

    config, ssp = cases["rom"]
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        record = json.loads(z.read("resources/buzzsim_config.json"))
    experiment = root.find(f"{{{NS['ssd']}}}DefaultExperiment")
    annotation = experiment.find(f"{{{NS['ssd']}}}Annotations/{{{NS['ssc']}}}Annotation")
    assert annotation.get("type") == "com.opensimulationplatform"
    fixed = annotation.find(f"{{{OSP_NS}}}Algorithm/{{{OSP_NS}}}FixedStepAlgorithm")
    assert float(fixed.get("baseStepSize")) == load_config(config).options.step
    # libcosim reads the element names with the literal osp: prefix
    with zipfile.ZipFile(ssp) as z:
        assert b"<osp:FixedStepAlgorithm" in z.read("SystemStructure.ssd")
    assert record == {"config": config.name, "native": True}


def test_the_buzz_example_uses_the_clis_q_inf() -> None:
    from pathlib import Path

    from solver.freestream import FreeStream

    example = Path(__file__).resolve().parents[1] / "examples" / "buzz_rom.toml"
    hinge = next(e for e in load_config(example).fmus if e.name == "hinge")
    assert hinge.parameters["q_inf"] == FreeStream(mach=0.82).q_inf  # buzzsim cosim --mach 0.82
