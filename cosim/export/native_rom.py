"""The trained NFM-MLP ROM as a native FMI 2.0 co-simulation FMU: plain C, no Python at run
time, for system simulators (Simulink, Dymola, OpenModelica, Amesim, ...).

    build_native_rom_fmu("rom.h5", "rom_native.fmu")     # buzzsim fmu build rom --native

The model file (layout: `rom.persistence`) is read and validated by `rom.NfmMlpRom.load`; its
arrays become the constants of a generated ``rom_weights.h``; ``rom_model.c`` (a port of
`rom.kernels.ensemble_step` with the same floating-point operations in the same order) and
``fmi2_slave.c`` (the FMI 2.0 interface) are compiled with the system C compiler
(`cosim.export.native_build`). The FMU has the variables, units, DefaultExperiment and sample-time
rule of the pythonfmu ROM FMU (`fmu_sources/buzzsim_rom_fmu.py`):

* input ``delta`` (rad), outputs ``C_MH`` (ensemble mean) and ``C_MH_std`` (ensemble
  population standard deviation), value references 0, 1, 2;
* discrete time with the ROM's sample time T_s (DefaultExperiment stepSize); a communication
  step h must be n T_s (n >= 1, to a relative 1e-9), else fmi2DoStep returns fmi2Error with a
  message in the FMI log; each of the n samples takes the held input;
* at initialization the outputs are those of sample 0 for delta(t_0) (delay lines at rest),
  and in initialization mode they are already available for the current input;
* the parameter ``mach`` (value reference 3, dimensionless, fixed: set before
  fmi2ExitInitializationMode; start: the trained Mach number, the middle of a trained range):
  a Mach number outside the file's training record (`rom.validity.TrainingRecord.mach_bounds`:
  the trained value +- `rom.validity.MACH_TOLERANCE`) is fmi2Error at
  fmi2ExitInitializationMode with a message naming it and the range, unless
  ``allow_extrapolation`` is true (the pythonfmu ROM FMU then logs a warning; this one accepts
  it silently);
* a Mach-scheduled ROM (`rom.NfmMlpRom.fit(schedule=...)`, trained by ``buzzsim rom train
  --schedule mach``) runs at ``mach`` anywhere in its trained range and refuses any other
  value, also with ``allow_extrapolation`` (as the pythonfmu ROM FMU). The scheduling variable
  enters as in `rom.kernels` (Zahn & Breitsamter 2020, eq. 1, extended by s): normalised
  s_n = (Ma - s_offset) / s_scale (the file's ``schedule_normalization``), a premise entry of
  the validity functions psi_i(z) = mu_i(z) / sum_l mu_l(z),
  mu_i(z) = exp(-1/2 sum_d ((z_d - c_id) / sigma_id)^2) (normalised Gaussians, Nelles'
  LOLIMOT) and an affine term of every local model
  y_i = (w_i0 + w_is s_n) + sum_l b_il u_{k-l} + sum_l a_il yhat_{k-l}, the bias folded as
  `rom.ensemble.pack_members` does;
* a |delta| beyond the training range recorded in the file (``training_delta_max``) is
  fmi2Error with a message, unless the Boolean parameter ``allow_extrapolation`` (value
  reference 4, default false) is true: then one fmi2Warning when delta first leaves it, as the
  pythonfmu ROM FMU does;
* full FMU state (delay lines, counters): get/set/serialize.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cosim.export.native_build import (
    TEMPLATES_DIR,
    NativeBuildError,
    Variable,
    build_native_fmu,
    c_string,
    check_platform,
    content_guid,
)
from rom.validity import MACH_PARAMETER_DESCRIPTION, TrainingRecord

if TYPE_CHECKING:
    from rom import NfmMlpRom

MODEL_IDENTIFIER = "BuzzsimRomNative"
C_FILES = ("fmi2_slave.c", "rom_model.c")
TEMPLATE_FILES = ("fmi2_slave.c", "buzz_model.h", "rom_model.c")


def rom_variables(mach_start: float) -> tuple[Variable, ...]:
    """The variables of the native ROM FMU, in value-reference order (the pythonfmu ROM
    FMU's)."""
    return (
        *VARIABLES[:3],
        Variable("mach", "parameter", "1", MACH_PARAMETER_DESCRIPTION, mach_start),
        VARIABLES[3],
    )


VARIABLES = (
    Variable("delta", "input", "rad", "aileron deflection, held over the step", 0.0),
    Variable("C_MH", "output", "1", "hinge moment coefficient, ensemble mean"),
    Variable("C_MH_std", "output", "1", "ensemble standard deviation of C_MH"),
    Variable(
        "allow_extrapolation",
        "parameter",
        "",
        "true: a |delta| beyond the training range only warns (the ROM extrapolates); "
        "false: it is an error",
        0.0,
        "Boolean",
    ),
)


def read_rom_arrays(path: str | Path) -> dict[str, np.ndarray | float | int]:
    """The arrays of a trained ROM file, validated by `rom.NfmMlpRom.load`.

    Returns the datasets of the layout in `rom.persistence` under their names (``lm_weights``
    is (J, M, 1 + C)). NativeBuildError names what is wrong with the file and what to do.
    """
    import h5py

    import rom

    path = Path(path)
    if not path.is_file():
        raise NativeBuildError(f"ROM file {str(path)!r} does not exist: give a trained rom.h5")
    try:
        model = rom.NfmMlpRom.load(path)
    except rom.RomFileError as exc:
        raise NativeBuildError(
            f"{exc}. The ROM file is corrupt or from an incompatible buzzsim version: train it "
            "again (buzzsim rom train data.h5 -o rom.h5) or re-save it with this version"
        ) from None
    names = (
        "normalization premise_signal premise_delay n_local_models centers sigmas lm_weights "
        "mlp_w1 mlp_b1 mlp_w2 mlp_b2 mlp_w3 mlp_b3 mlp_in_offset mlp_in_scale mlp_out_offset "
        "mlp_out_scale"
    ).split()
    with h5py.File(path, "r") as f:
        arrays: dict[str, np.ndarray | float | int] = {n: np.asarray(f[n][()]) for n in names}
        for name in ("input_delays", "output_delays", "mlp_delays"):
            arrays[name] = int(f[name][()])
        record = TrainingRecord.from_attrs(dict(f.attrs))
    # rad; 0: not recorded (no warning)
    arrays["training_delta_max"] = 0.0 if record.delta_max is None else record.delta_max
    arrays["mach_start"] = record.default_mach
    arrays["mach_range"] = record.mach_bounds()
    arrays["sample_time"] = float(model.sample_time_)
    if model.scheduled:
        _check_mach_schedule(path, model, record)
        arrays["schedule_normalization"] = np.asarray(model.schedule_normalization_)
    _check_indices(path, arrays)
    return arrays


def _check_mach_schedule(path: Path, model: NfmMlpRom, record: TrainingRecord) -> None:
    """A scheduled ROM runs in the native FMU only if its scheduling variable is the Mach
    number of the training record (the FMU's ``mach`` parameter), over the model's
    ``schedule_range_``; NativeBuildError otherwise."""
    if record.schedule != "mach" or record.mach_range != model.schedule_range_:
        raise NativeBuildError(
            f"{path}: a scheduled ROM whose training record does not schedule it on the Mach "
            f"number over its range {model.schedule_range_} (record: schedule "
            f"{record.schedule!r}, Mach {record.mach_range}), which the native FMU's mach "
            "parameter needs: train it with buzzsim rom train --schedule mach"
        )


def _check_indices(path: Path, arrays: dict) -> None:
    """What the C code indexes with must be in range (an out-of-range premise delay would read
    outside the delay lines); NativeBuildError otherwise."""
    sample_time = arrays["sample_time"]
    if not (np.isfinite(sample_time) and sample_time > 0):
        raise NativeBuildError(f"{path}: sample_time {sample_time!r} s must be > 0")
    m, n = arrays["input_delays"], arrays["output_delays"]
    kinds, delays = np.asarray(arrays["premise_signal"]), np.asarray(arrays["premise_delay"])
    if kinds.size < 1:
        raise NativeBuildError(f"{path}: the premise is empty; a ROM needs >= 1 premise entry")
    # u(k-i): 0 <= i <= m; y(k-i): 1 <= i <= n; the scheduling variable s: 0
    low = np.where(kinds == 1, 1, 0)
    high = np.select([kinds == 0, kinds == 1], [m, n], 0)
    bad = np.flatnonzero((delays < low) | (delays > high))
    if bad.size:
        i = int(bad[0])
        raise NativeBuildError(
            f"{path}: premise entry {i} has delay {int(delays[i])}, allowed {int(low[i])} .. "
            f"{int(high[i])} (m = {m}, n = {n}): the file is corrupt, train the ROM again"
        )


def _c_array(values: np.ndarray, ctype: str = "double") -> str:
    """A C initializer of nested braces; doubles written as shortest round-trip literals
    (infinities as math.h's INFINITY)."""
    arr = np.asarray(values)
    if arr.ndim == 0:
        if ctype != "double":
            return str(int(arr))
        x = float(arr)
        return repr(x) if np.isfinite(x) else ("-INFINITY" if x < 0 else "INFINITY")
    if arr.shape[0] == 0:
        return "{0}"
    items = [_c_array(a, ctype) for a in arr]
    sep = ",\n" if arr.ndim > 1 else ", "
    return "{" + sep.join(items) + "}"


def _padded(arr: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """`arr` zero-padded to `shape` (C has no zero-length arrays: empty axes become 1)."""
    out = np.zeros(shape)
    out[tuple(slice(0, s) for s in arr.shape)] = arr
    return out


def model_major(arrays: dict) -> dict[str, np.ndarray]:
    """The local-model arrays with the model index innermost, each member's models padded to
    a multiple of 4 (padding: centre 0, width 1, weights 0; never weighted): ``offsets``
    (J + 1,) where member j's models start, ``centers``/``sigmas`` (p, L) with L the padded
    total, ``pad`` (L,) 0 for a model and -inf for padding (added to the validity exponent),
    ``block_member`` (L / 4,) the member each block of four models belongs to (member j's
    blocks: ``offsets[j] // 4`` .. ``offsets[j + 1] // 4 - 1``), ``weights``
    (L / 4, 1 + C [+ 1], 4): the weights of four models side by side, regressor by regressor (a
    scheduled ROM's w_is last, unfolded) - the layout `rom_model.c` loops over."""
    n_lm = np.asarray(arrays["n_local_models"], dtype=np.int64)
    centers, sigmas = np.asarray(arrays["centers"]), np.asarray(arrays["sigmas"])
    weights = np.asarray(arrays["lm_weights"])
    padded = -(-n_lm // 4) * 4
    offsets = np.concatenate(([0], np.cumsum(padded)))
    total = int(offsets[-1])
    ct, st = np.zeros((centers.shape[2], total)), np.ones((sigmas.shape[2], total))
    wt, pad = np.zeros((weights.shape[2], total)), np.full(total, -np.inf)
    for j, (start, count) in enumerate(zip(offsets[:-1], n_lm, strict=False)):
        ct[:, start : start + count] = centers[j, :count].T
        st[:, start : start + count] = sigmas[j, :count].T
        wt[:, start : start + count] = weights[j, :count].T
        pad[start : start + count] = 0.0
    blocks = np.ascontiguousarray(wt.reshape(wt.shape[0], total // 4, 4).transpose(1, 0, 2))
    block_member = np.repeat(np.arange(n_lm.size), padded // 4)
    return {
        "offsets": offsets,
        "block_member": block_member,
        "centers": ct,
        "sigmas": st,
        "weights": blocks,
        "pad": pad,
    }


def _schedule_defines(arrays: dict) -> str:
    """The model_config.h lines of the scheduling variable: ROM_SCHEDULED, and for a scheduled
    ROM the normalisation s_n = (mach - ROM_S_OFFSET) / ROM_S_SCALE of `rom.NfmMlpRom`."""
    if "schedule_normalization" not in arrays:
        return "#define ROM_SCHEDULED 0 /* no scheduling variable */"
    offset, scale = (float(x) for x in arrays["schedule_normalization"])
    return (
        "#define ROM_SCHEDULED 1 /* Mach-scheduled: premise kind 2 and w_is (ROM_WB's last "
        "row) take s_n */\n"
        f"#define ROM_S_OFFSET {offset!r} /* s_n = (mach - ROM_S_OFFSET) / ROM_S_SCALE */\n"
        f"#define ROM_S_SCALE {scale!r}"
    )


def rom_sources(arrays: dict, guid: str) -> dict[str, str]:
    """The generated headers (model_config.h, rom_weights.h) and the C templates."""
    j, _, p = np.asarray(arrays["centers"]).shape
    m, n, d = arrays["input_delays"], arrays["output_delays"], arrays["mlp_delays"]
    h1, h2 = int(np.asarray(arrays["mlp_w1"]).shape[1]), int(np.asarray(arrays["mlp_w2"]).shape[1])
    h1d, h2d, d_in = max(h1, 1), max(h2, 1), 2 * d + 2
    local = model_major(arrays)
    total = int(local["offsets"][-1])
    jp = -(-j // 4) * 4  # the MLP's member lanes, padded to a multiple of 4 (zeros)
    config = f"""/* generated by cosim/export/native_rom.py: identity, sizes, state of the FMU */
#ifndef MODEL_CONFIG_H
#define MODEL_CONFIG_H

#define MODEL_IDENTIFIER {c_string(MODEL_IDENTIFIER)}
#define MODEL_GUID {c_string("{" + guid + "}")}

#define N_REALS 4
#define VR_DELTA 0
#define VR_C_MH 1
#define VR_C_MH_STD 2
#define VR_MACH 3
#define N_BOOLEANS 1
#define BOOLEAN_VR0 4 /* allow_extrapolation */

#define ROM_J {j}            /* ensemble members */
#define ROM_JP {jp}           /* MLP member lanes, padded to 4k */
#define ROM_LT {total}          /* local models of all members, each member's padded to 4k */
#define ROM_P {p}            /* premise entries */
#define ROM_M {m}            /* input delays m */
#define ROM_N {n}            /* output delays n */
#define ROM_DM {d}           /* MLP delays d */
#define ROM_D_IN {d_in}         /* MLP inputs 2 d + 2 */
#define ROM_H1 {h1}           /* MLP hidden neurons */
#define ROM_H2 {h2}
#define ROM_H1D {h1d}
#define ROM_H2D {h2d}
#define ROM_SAMPLE_TIME {arrays["sample_time"]!r} /* s */
#define ROM_DELTA_MAX {arrays["training_delta_max"]!r} /* rad, largest trained |delta|; 0: none */
#define ROM_MACH_START {arrays["mach_start"]!r} /* the trained Mach number */
#define ROM_MACH_LO {_c_array(np.float64(arrays["mach_range"][0]))} /* the Mach numbers it takes */
#define ROM_MACH_HI {_c_array(np.float64(arrays["mach_range"][1]))}
{_schedule_defines(arrays)}

typedef struct {{
    double r[N_REALS];               /* delta, C_MH, C_MH_std, mach */
    double ubuf[2 * (ROM_M + 1)];    /* input delay line (doubled ring buffer) */
    double ybuf[ROM_J][2 * ROM_N];   /* each member's NFM output delay line */
    long long pos[3];                /* ring positions pu, py; started flag */
    long long n_steps;               /* samples taken */
    int warned;                      /* the training-range warning was given */
    int b[N_BOOLEANS];               /* allow_extrapolation */
    /* scratch of one step: validity functions and local-model outputs of all members, the
     * members' NFM outputs, MLP inputs and hidden layers (members innermost), outputs */
    double psi[ROM_LT], acc[ROM_LT], yhat[ROM_J];
    double v[ROM_D_IN][ROM_JP], h1[ROM_H1D][ROM_JP], h2[ROM_H2D][ROM_JP];
    double y_members[ROM_J];
}} ModelData;

#endif
"""
    a = {k: np.asarray(v) for k, v in arrays.items() if isinstance(v, np.ndarray)}
    members_last = {
        "ROM_W1[ROM_H1D][ROM_D_IN][ROM_JP]": _padded(
            _padded(a["mlp_w1"], (j, h1d, d_in)).transpose(1, 2, 0), (h1d, d_in, jp)
        ),
        "ROM_B1[ROM_H1D][ROM_JP]": _padded(_padded(a["mlp_b1"], (j, h1d)).T, (h1d, jp)),
        "ROM_W2[ROM_H2D][ROM_H1D][ROM_JP]": _padded(
            _padded(a["mlp_w2"], (j, h2d, h1d)).transpose(1, 2, 0), (h2d, h1d, jp)
        ),
        "ROM_B2[ROM_H2D][ROM_JP]": _padded(_padded(a["mlp_b2"], (j, h2d)).T, (h2d, jp)),
        "ROM_W3[ROM_H2D][ROM_J]": _padded(a["mlp_w3"], (j, h2d)).T,
        "ROM_IN_OFF[ROM_D_IN][ROM_J]": a["mlp_in_offset"].T,
        "ROM_IN_IS[ROM_D_IN][ROM_J]": 1.0 / a["mlp_in_scale"].T,
    }
    data = {
        "ROM_NORM[4]": a["normalization"],
        "ROM_CT[ROM_P][ROM_LT]": local["centers"],
        "ROM_IS[ROM_P][ROM_LT]": 1.0 / local["sigmas"],
        "ROM_WB[ROM_LT / 4][ROM_M + ROM_N + 2 + ROM_SCHEDULED][4]": local["weights"],
        "ROM_PAD[ROM_LT]": local["pad"],
        **members_last,
        "ROM_B3[ROM_J]": a["mlp_b3"],
        "ROM_OUT_OFF[ROM_J]": a["mlp_out_offset"],
        "ROM_OUT_SC[ROM_J]": a["mlp_out_scale"],
    }
    ints = {
        "ROM_PREM_KIND[ROM_P]": a["premise_signal"],
        "ROM_PREM_DELAY[ROM_P]": a["premise_delay"],
        "ROM_N_LM[ROM_J]": a["n_local_models"],
        "ROM_OFF[ROM_J + 1]": local["offsets"],
        "ROM_BLOCK_MEMBER[ROM_LT / 4]": local["block_member"],
        "ROM_BLOCKS[ROM_J + 1]": local["offsets"] // 4,
    }
    lines = [
        "/* generated by cosim/export/native_rom.py: the trained arrays of the ROM",
        " * (rom/persistence.py layout, normalised units of rom/kernels.py; local models of all",
        " * members and MLP layers stored model- and member-innermost, see model_major), written",
        " * as exact round-trip literals */",
        "#ifndef ROM_WEIGHTS_H",
        "#define ROM_WEIGHTS_H",
        "",
    ]
    for decl, values in ints.items():
        lines.append(f"static const long {decl} = {_c_array(values, 'long')};")
    for decl, values in data.items():
        lines.append(f"static const double {decl} = {_c_array(values)};")
    lines += ["", "#endif", ""]
    sources = {name: (TEMPLATES_DIR / name).read_text() for name in TEMPLATE_FILES}
    sources["model_config.h"] = config
    sources["rom_weights.h"] = "\n".join(lines)
    return sources


def build_native_rom_fmu(
    model: str | Path,
    output: str | Path,
    *,
    compiler: str | None = None,
    check: bool = True,
) -> Path:
    """Generate, compile, pack and validate the native ROM FMU.

    Parameters
    ----------
    model
        Trained ROM, HDF5 file written by `rom.NfmMlpRom.save`.
    output
        The .fmu file to write (folders are created).
    compiler
        C compiler (name or path); default $CC, else gcc, else cc.
    check
        Run `fmpy validate` and raise NativeBuildError on any problem.

    Returns
    -------
    The path of the FMU.
    """
    check_platform()
    model_path = Path(model)
    arrays = read_rom_arrays(model_path)
    templates = [(TEMPLATES_DIR / name).read_bytes() for name in TEMPLATE_FILES]
    guid = content_guid(model_path.read_bytes(), *templates)
    sources = rom_sources(arrays, guid)
    step = float(arrays["sample_time"])
    description = (
        "buzzsim NFM-MLP reduced-order model delta -> C_MH (eq. 3) in plain C, sample time "
        f"{step:g} s: communication steps must be multiples of it"
    )
    return build_native_fmu(
        Path(output),
        model_identifier=MODEL_IDENTIFIER,
        guid=guid,
        description=description,
        variables=rom_variables(float(arrays["mach_start"])),
        step_size=step,
        sources=sources,
        c_files=C_FILES,
        compiler=compiler,
        check=check,
    )
