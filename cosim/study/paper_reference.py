"""Published numbers of Zahn & Breitsamter, Aerospace 2020, 7, 162 (URANS, ANSYS Fluent,
NACA 65(1)-213, Re = 20.7e6, alpha = -1 deg), that buzzsim's results are compared with.

Copied from the paper's Tables 1-3 and Sections 4.2 and 5 (the section is named with each).
"""

from __future__ import annotations

#: Table 1: reduced frequency k = 2 pi f c / U_inf of the buzz limit cycle, by Mach number
TABLE1_K_BUZZ = {0.80: 0.67, 0.82: 0.76, 0.83: 0.79}
#: Section 4.1: initial deflection of each buzz case, deg (> 0 trailing edge up, as buzzsim)
BUZZ_DELTA_START_DEG = {0.80: 0.0, 0.82: 4.0, 0.83: 0.0}
#: Section 4.2.2: aileron moment of inertia, kg m^2 per m of span
INERTIA = 0.554
#: Table 2: fit factor Q(C_MH) in % of the ROM for harmonic motion, delta -12/+9 deg, M 0.82
TABLE2_Q_HARMONIC = {0.5: 91.37, 0.6: 92.89, 0.7: 92.45, 0.8: 91.06}
HARMONIC_DELTA_MIN_DEG = -12.0
HARMONIC_DELTA_MAX_DEG = 9.0
#: Table 3: fit factors in % of the ROM against CFD in the free (buzz) cases
TABLE3_Q_DELTA = {0.80: 84.37, 0.82: 90.89, 0.83: 88.47}
TABLE3_Q_CMH = {0.80: 85.12, 0.82: 89.05, 0.83: 88.83}
#: Section 4.2.1: free-run fit factor on the APRBS training data (Figure 7), %
Q_TRAINING = 92.4
#: Section 4.1: APRBS amplitude range of the training signal, deg; Mach number, alpha
TRAINING_DELTA_MAX_DEG = 12.0
TRAINING_MACH = 0.82
ALPHA_DEG = -1.0
#: Section 4.2: ROM hyperparameters (delays from the Lipschitz index, 1 % stopping rule)
DELAYS = 150
MAX_LOCAL_MODELS = 20
MLP_HIDDEN = (5, 2)
N_MONTE_CARLO = 10
#: Section 5: computational effort, CPU hours (16 cores for the CFD)
CPU_HOURS = {
    "cfd_training_data": 1150.0,
    "rom_training": 2.0,
    "cfd_per_harmonic_case": 48.0 * 16,  # 48 h on 16 cores: 3072 CPU h for four cases
    "rom_per_harmonic_case": 2.0,
    "cfd_per_buzz_case": 36.0 * 16,  # 1728 CPU h for three cases
    "rom_per_buzz_case": 2.5,  # "approximately 2.5 CPU hours", 10 CPU h for 3 (sic)
}
#: Section 5: speed-ups reported (aerodynamic and aeroelastic studies, training included)
SPEEDUP_AERODYNAMIC = 240.0
SPEEDUP_AEROELASTIC = 57.6
