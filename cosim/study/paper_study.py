"""The paper's study (Zahn & Breitsamter 2020, Sec. 4-5) as a `cosim.study.reproduce.Pipeline`.

    study = PaperStudy()                       # the size that fits this machine (see below)
    pipe = paper_pipeline(study, "runs/paper")
    pipe.run()

(`cosim.study.reproduce_paper.reproduce_paper` runs it and writes the report.)

Stages (name: what, depends on):

* ``cfd_training``: forced-motion CFD, APRBS within +-12 deg, M 0.82, alpha -1 deg (Sec. 4.1);
* ``orders``: Lipschitz delay orders (He & Asada 1993) of the training data (Sec. 4.2);
* ``rom``: the NFM-MLP ensemble (N_MC members as tasks) on the training data (Sec. 4.2);
* ``rom_training_fit``: the ROM's free run on the training signal (Figure 7, Q = 92.4 %);
* ``cfd_harmonic_k0.5`` ..: forced harmonic CFD, delta -12/+9 deg (Figures 8-9, Table 2);
* ``rom_harmonic``: the ROM on the same signals, fit factors per k (Table 2);
* ``cfd_buzz_M0.80`` ..: monolithic free-aileron CFD, I_H = 0.554, k = 0 (Table 1);
* ``cfdfmu_buzz_M0.82`` ..: the CFD FMU + hinge FMU through the master (issue 5);
* ``rom_buzz``: the ROM FMU + hinge FMU through the master at every Mach number, fit factors
  of delta and C_MH against the monolithic CFD (Figures 11-13, Tables 1 and 3).

`PaperStudy` holds every size and setting; its defaults are the reduced study that fits two
shared cores in an evening (coarse grid, 6000 training steps, ...), `PaperStudy.paper()` the
paper's own sizes where they are known. Every value enters the cache keys.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cosim.study import paper_reference as ref
from cosim.study.reproduce import Pipeline, Stage
from cosim.study.reproduce_stages import (
    cfd_fmu_buzz_stage,
    forced_cfd_stage,
    free_cfd_stage,
    harmonic_signal,
    orders_stage,
    rom_buzz_stage,
    rom_harmonic_stage,
    rom_stage,
    rom_training_fit_stage,
)
from rom.signals import training_signal


@dataclass(frozen=True)
class PaperStudy:
    """Sizes and settings of the reproduced study (defaults: the reduced one).

    CFD: ``grid`` level and ``dt`` (s) for every CFD run (the ROM must see the same grid it
    is compared with); ``cfd_extra``: further `solver.stepper.CfdConfig` fields; the
    training and harmonic runs at ``train_mach``, every run at ``alpha_deg`` (the paper's
    0.82 and -1 deg; a user's own case sets its own).
    Training: ``train_steps`` of the APRBS, its seed, hold range (steps), rate limit (deg per
    step) and amplitude (deg).
    ROM: ``max_order`` searched by the Lipschitz index, ``delays`` used (None: the Lipschitz
    orders), and the NfmMlpRom hyperparameters.
    Validation: reduced frequencies and periods of the harmonic runs; Mach numbers, initial
    deflections and end time of the buzz runs; ``cfd_fmu_machs``: the buzz cases also run
    with the CFD FMU through the master.
    """

    grid: str = "coarse"
    dt: float = 5e-4
    train_mach: float = ref.TRAINING_MACH
    alpha_deg: float = ref.ALPHA_DEG
    cfd_extra: dict[str, Any] = field(default_factory=dict)
    checkpoint_every: int = 100
    train_steps: int = 6000
    train_seed: int = 2020
    min_hold: int = 15
    max_hold: int = 120
    max_rate_deg: float = 2.0
    delta_max_deg: float = ref.TRAINING_DELTA_MAX_DEG
    max_order: int = 150
    delays: int | None = None
    max_local_models: int = ref.MAX_LOCAL_MODELS
    mlp_hidden: tuple[int, int] = ref.MLP_HIDDEN
    n_monte_carlo: int = ref.N_MONTE_CARLO
    random_state: int = 0
    harmonic_k: tuple[float, ...] = tuple(ref.TABLE2_Q_HARMONIC)
    harmonic_periods: float = 4.0
    buzz_machs: tuple[float, ...] = tuple(ref.TABLE1_K_BUZZ)
    buzz_t_end: float = 0.5
    cfd_fmu_machs: tuple[float, ...] = (0.82,)
    inertia: float = ref.INERTIA

    def cfd(self, mach: float) -> dict[str, Any]:
        """The `CfdConfig` fields of a run at ``mach`` (without delta_start, set by each run):
        the ones this study sets, checked by building the config. These enter the cache keys;
        the solver's defaults for the other fields are code, like the solver itself (a stage
        output stores the effective configuration and a fingerprint of the solver source)."""
        from solver.stepper import CfdConfig

        fields = {
            "airfoil": "naca651213",
            "mach": mach,
            "alpha_deg": self.alpha_deg,
            "grid": self.grid,
            "dt": self.dt,
            **self.cfd_extra,
        }
        CfdConfig(**fields)
        return fields

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def harmonic_name(k: float) -> str:
    return f"cfd_harmonic_k{k:.2f}"


def buzz_name(kind: str, mach: float) -> str:
    return f"{kind}_buzz_M{mach:.2f}"


def paper_pipeline(study: PaperStudy, root: str | Path) -> Pipeline:
    """The stages of the module docstring for ``study`` under ``root``."""
    pipe = Pipeline(root)
    delta = training_signal(
        study.train_steps,
        delta_max_deg=study.delta_max_deg,
        min_hold=study.min_hold,
        max_hold=study.max_hold,
        max_rate_deg=study.max_rate_deg,
        start_hold=61,
        seed=study.train_seed,
    )
    pipe.add(
        Stage(
            "cfd_training",
            forced_cfd_stage,
            {
                "cfd": study.cfd(study.train_mach),
                "delta": delta,
                "checkpoint_every": study.checkpoint_every,
            },
        )
    )
    for k in study.harmonic_k:
        signal = harmonic_signal(
            k,
            ref.HARMONIC_DELTA_MIN_DEG,
            ref.HARMONIC_DELTA_MAX_DEG,
            study.harmonic_periods,
            study.dt,
        )
        pipe.add(
            Stage(
                harmonic_name(k),
                forced_cfd_stage,
                {
                    "cfd": study.cfd(study.train_mach),
                    "delta": signal,
                    "checkpoint_every": study.checkpoint_every,
                },
            )
        )
    pipe.add(
        Stage("orders", orders_stage, {"max_order": study.max_order}, depends=("cfd_training",))
    )
    hyper = {
        "max_local_models": study.max_local_models,
        "mlp_hidden": list(study.mlp_hidden),
        "n_monte_carlo": study.n_monte_carlo,
        "random_state": study.random_state,
    }
    pipe.add(
        Stage(
            "rom",
            rom_stage,
            {"delays": study.delays, "hyperparameters": hyper},
            depends=("cfd_training",) if study.delays is not None else ("cfd_training", "orders"),
        )
    )
    pipe.add(Stage("rom_training_fit", rom_training_fit_stage, depends=("cfd_training", "rom")))
    harmonics = tuple(harmonic_name(k) for k in study.harmonic_k)
    pipe.add(Stage("rom_harmonic", rom_harmonic_stage, depends=("rom", *harmonics)))
    cases = []
    for mach in study.buzz_machs:
        delta_start = ref.BUZZ_DELTA_START_DEG.get(round(mach, 2), 0.0)
        cases.append({"mach": mach, "delta_start_deg": delta_start})
        free = {
            "cfd": study.cfd(mach),
            "inertia": study.inertia,
            "stiffness": 0.0,
            "delta_start_deg": delta_start,
            "t_end": study.buzz_t_end,
            "checkpoint_every": study.checkpoint_every,
        }
        pipe.add(Stage(buzz_name("cfd", mach), free_cfd_stage, free))
        if mach in study.cfd_fmu_machs:
            fmu = {k: free[k] for k in ("cfd", "inertia", "delta_start_deg", "t_end")}
            pipe.add(Stage(buzz_name("cfdfmu", mach), cfd_fmu_buzz_stage, fmu))
    pipe.add(
        Stage(
            "rom_buzz",
            rom_buzz_stage,
            {"cases": cases, "inertia": study.inertia, "t_end": study.buzz_t_end},
            depends=("rom", "cfd_training", *(buzz_name("cfd", m) for m in study.buzz_machs)),
        )
    )
    return pipe
