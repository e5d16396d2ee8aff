"""Drive buzzsim FMUs through third-party importers, one run per process (tests/test_fmu_hosts.py).

    python tests/fmu_hosts_driver.py loop HOST HINGE.fmu ROM.fmu STEPS DELTA_START Q_INF
    python tests/fmu_hosts_driver.py hostile KIND FMU.fmu
    python tests/fmu_hosts_driver.py ssp PACKAGE.ssp T_END

``loop``: the buzz loop hinge.delta -> rom.delta, rom.C_MH -> hinge.C_MH with the step 5e-4 s
in HOST (libcosim: libcosimpy; ecos: ecospy in this process; ecos-proxy: ecospy with every FMU
in its own proxyfmu process), printed as JSON {"delta": [...], "C_MH": [...]} after each step.
``hostile``: hostile calls through fmpy's raw FMI 2.0 binding, printed as JSON {case: status}
(0 ok .. 4 fatal); the process must end normally after fmi2Terminate and fmi2FreeInstance.
``ssp``: libcosim loads the package with no step given and simulates to T_END.
A crash of the host shows as the exit code of this process.
"""

from __future__ import annotations

import json
import math
import sys

H = 5e-4


def _vrs(path: str) -> dict[str, int]:
    from fmpy import read_model_description

    return {v.name: v.valueReference for v in read_model_description(path).modelVariables}


def loop_libcosim(hinge: str, rom: str, steps: int, start: dict) -> dict[str, list[float]]:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    hv, rv = _vrs(hinge), _vrs(rom)
    ex = CosimExecution.from_step_size(step_size=round(H * 1e9))
    h = ex.add_local_slave(CosimLocalSlave(fmu_path=hinge, instance_name="hinge"))
    r = ex.add_local_slave(CosimLocalSlave(fmu_path=rom, instance_name="rom"))
    for name, value in start.items():
        ex.real_initial_value(h, hv[name], value)
    ex.connect_real_variables(h, hv["delta"], r, rv["delta"])
    ex.connect_real_variables(r, rv["C_MH"], h, hv["C_MH"])
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    out: dict[str, list[float]] = {"delta": [], "C_MH": []}
    for _ in range(steps):
        if not ex.step():
            raise RuntimeError(f"libcosim step failed: {ex.status()}")
        out["delta"].append(observer.last_real_values(h, [hv["delta"]])[0])
        out["C_MH"].append(observer.last_real_values(r, [rv["C_MH"]])[0])
    return out


def ssp_libcosim(ssp: str, t_end: float) -> dict[str, float]:
    """Load an SSP with libcosim without giving a step (it reads the SSD's OSP annotation)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp_path=ssp)
    if not ex.simulate_until(target_time=round(t_end * 1e9)):
        raise RuntimeError(f"libcosim failed: {ex.status()}")
    return {"time": ex.status().current_time * 1e-9, "slaves": ex.num_slaves()}


def loop_ecos(hinge: str, rom: str, steps: int, start: dict, proxy: bool) -> dict:
    from ecospy import EcosSimulation, EcosSimulationStructure

    prefix = "proxyfmu://localhost?file=" if proxy else ""
    structure = EcosSimulationStructure()
    structure.add_model("hinge", prefix + hinge)
    structure.add_model("rom", prefix + rom)
    structure.make_real_connection("hinge::delta", "rom::delta")
    structure.make_real_connection("rom::C_MH", "hinge::C_MH")
    structure.add_parameter_set("start", {f"hinge::{k}": v for k, v in start.items()})
    out: dict[str, list[float]] = {"delta": [], "C_MH": []}
    with EcosSimulation(structure=structure, step_size=H) as sim:
        sim.init(parameter_set="start")
        for _ in range(steps):
            sim.step()
            out["delta"].append(sim.get_real("hinge::delta"))
            out["C_MH"].append(sim.get_real("rom::C_MH"))
        sim.terminate()
    return out


def hostile(kind: str, path: str) -> dict[str, int]:
    """Statuses of hostile calls on one FMU of `kind` (rom, hinge, rom-native-state)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    folder = extract(path)
    out: dict[str, int] = {}

    def fresh(params: dict[str, float] | None = None, inputs: dict | None = None) -> FMU2Slave:
        fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=folder,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=kind,
        )
        fmu.instantiate(loggingOn=False)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        for name, value in {**(params or {}), **(inputs or {})}.items():
            fmu.setReal([vr[name]], [value])
        return fmu

    def status(case: str, call) -> None:
        try:
            call()
            out[case] = 0
        except FMICallException as exc:
            out[case] = int(exc.status)

    def close(fmu: FMU2Slave) -> None:
        status(f"terminate after {len(out)}", fmu.terminate)
        fmu.freeInstance()

    if kind == "rom":
        fmu = fresh()
        fmu.exitInitializationMode()
        status("unknown value reference", lambda: fmu.getReal([9999]))
        status("get after it", lambda: fmu.getReal([vr["C_MH"]]))
        status("h = 0", lambda: fmu.doStep(0.0, 0.0))
        status("h = 0.7 T_s", lambda: fmu.doStep(0.0, 0.7 * H))
        close(fmu)
        fmu = fresh()
        fmu.exitInitializationMode()
        fmu.setReal([vr["delta"]], [math.nan])
        status("NaN delta", lambda: fmu.doStep(0.0, H))
        close(fmu)
        fmu = fresh()
        fmu.exitInitializationMode()
        status("state bytes that are no state", lambda: fmu.deSerializeFMUstate(b"\x80no"))
        close(fmu)
    elif kind == "hinge":
        fmu = fresh()
        fmu.exitInitializationMode()
        status("unknown value reference", lambda: fmu.setReal([9999], [1.0]))
        fmu.setReal([vr["C_MH"]], [math.nan])
        status("NaN moment", lambda: fmu.doStep(0.0, H))
        close(fmu)
        fmu = fresh()
        fmu.exitInitializationMode()
        fmu.setReal([vr["C_MH"]], [math.inf])
        status("inf moment", lambda: fmu.doStep(0.0, H))
        close(fmu)
        fmu = fresh()
        fmu.exitInitializationMode()
        status("h < 0", lambda: fmu.doStep(0.0, -H))
        close(fmu)
        for name, value in (("I_H", 0.0), ("k", -1.0), ("q_inf", math.nan), ("c_ref", 0.0)):
            fmu = fresh({name: value})
            status(f"{name}={value}", fmu.exitInitializationMode)
            close(fmu)
    elif kind == "rom-native-state":
        fmu = fresh()
        fmu.exitInitializationMode()
        fmu.doStep(0.0, H)
        state = fmu.serializeFMUstate(fmu.getFMUstate())
        status("a state of this FMU", lambda: fmu.setFMUstate(fmu.deSerializeFMUstate(state)))
        # ModelData (after the header: magic 24 + GUID 64 + size 8 bytes) starts with
        # r[3], then ubuf[2 (m + 1)], ybuf[J][2 n], then the ring positions pos[3]
        header = 24 + 64 + 8
        bad = bytearray(state)
        for offset in range(header, len(bad) - 8, 8):  # every aligned 8-byte word
            word = int.from_bytes(bad[offset : offset + 8], "little")
            if word == 0 or word > 1 << 40:
                continue
            bad[offset : offset + 8] = (10**9).to_bytes(8, "little")  # an integer far off
            break
        corrupt = bytes(bad)
        status("ring position 10**9", lambda: fmu.setFMUstate(fmu.deSerializeFMUstate(corrupt)))
        status("step after it", lambda: fmu.doStep(H, H))
        close(fmu)
    else:
        raise SystemExit(f"unknown kind {kind!r}")
    return out


def main() -> None:
    mode, *args = sys.argv[1:]
    if mode == "loop":
        host, hinge, rom, steps, delta_start, q_inf = args
        start = {"delta_start": float(delta_start), "q_inf": float(q_inf)}
        if host == "libcosim":
            out = loop_libcosim(hinge, rom, int(steps), start)
        else:
            out = loop_ecos(hinge, rom, int(steps), start, proxy=host == "ecos-proxy")
    elif mode == "ssp":
        out = ssp_libcosim(args[0], float(args[1]))
    else:
        out = hostile(*args)
    print("RESULT " + json.dumps(out))


if __name__ == "__main__":
    main()
