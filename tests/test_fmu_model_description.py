"""What every buzzsim FMU's modelDescription declares (issue 13.6): output dependencies in
ModelStructure, Integer parameters as Integer, SI angles with deg as their display unit, a
generationTool with buzzsim's version, content-based GUIDs (a rebuild of the same model gives
the same GUID, another model another one)."""

from importlib.metadata import version

import pytest
from fmpy import read_model_description

from cosim.export.fmu_build import build_fmu
from cosim.export.native_hinge import build_native_hinge_fmu


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("md")
    return {
        "hinge": build_fmu("hinge", folder / "hinge.fmu", parameters={"delta_start": 0.07}),
        "hinge again": build_fmu("hinge", folder / "again.fmu", parameters={"delta_start": 0.07}),
        "hinge other": build_fmu("hinge", folder / "other.fmu", parameters={"delta_start": 0.05}),
        "native hinge": build_native_hinge_fmu(folder / "native.fmu"),
        "signal": build_fmu("signal", folder / "signal.fmu", parameters={"seed": 3}),
        "cfd": build_fmu("cfd", folder / "cfd.fmu"),
    }


def _dependencies(md) -> dict[str, list[str]]:
    return {u.variable.name: [d.name for d in u.dependencies] for u in md.outputs}


@pytest.mark.parametrize("kind", ["hinge", "native hinge"])
def test_only_the_hinge_moment_is_direct_feedthrough(built, kind) -> None:
    md = read_model_description(str(built[kind]))
    assert _dependencies(md) == {"delta": [], "delta_dot": [], "M_H": ["C_MH"]}


def test_counts_and_seeds_are_integer_parameters(built) -> None:
    cfd = {v.name: v for v in read_model_description(str(built["cfd"])).modelVariables}
    signal = {v.name: v for v in read_model_description(str(built["signal"])).modelVariables}
    assert (cfd["subiter_max"].type, signal["seed"].type) == ("Integer", "Integer")
    assert signal["seed"].start == "3"


def test_angles_are_rad_shown_in_deg(built) -> None:
    cfd = {v.name: v for v in read_model_description(str(built["cfd"])).modelVariables}
    assert cfd["alpha"].unit == "rad" and float(cfd["alpha"].start) < 0  # -1 deg in rad
    for kind in ("hinge", "native hinge"):
        md = read_model_description(str(built[kind]))
        delta = next(v for v in md.modelVariables if v.name == "delta")
        assert (delta.unit, delta.displayUnit) == ("rad", "deg")
        rad = next(u for u in md.unitDefinitions if u.name == "rad")
        assert [(d.name, d.factor) for d in rad.displayUnits] == [("deg", 57.29577951308232)]


def test_the_generation_tool_names_the_version(built) -> None:
    for kind in ("hinge", "native hinge"):
        tool = read_model_description(str(built[kind])).generationTool
        assert tool.startswith(f"buzzsim {version('buzzsim')}"), tool


def test_guids_are_content_based(built) -> None:
    guid = {k: read_model_description(str(built[k])).guid for k in built}
    assert guid["hinge"] == guid["hinge again"]
    assert guid["hinge"] != guid["hinge other"]
