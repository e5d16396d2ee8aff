#!/bin/sh
# Steady holds for a case's own-Mach ROM (rom_stability.md section 10): the holds6 signal of
# training_cfd.py (+-2.5, +-4, +-3.25 deg, 400 steps each) about the case's equilibrium,
# Euler coarse CFD, then the ROM on the case's chirps + the holds (m = n = 15, 10 members) and
# its buzz loop (`buzzsim cosim`, mid-step hold) from the case's release.
# Usage: sh docs/validation/rom_stability/mach/run_holds.sh FOLDER MACH CENTER_DEG \
#            DELTA_START_DEG INERTIA    (FOLDER holds the case's chirp run train_m081.h5)
# M 0.80: sh .../run_holds.sh docs/validation/rom_stability/mach/M0.80 0.80 1.27 0 0.554
# M 0.81: sh .../run_holds.sh docs/validation/own_case/run_chirp 0.81 1.18 2 0.8
# M 0.83: sh .../run_holds.sh docs/validation/rom_stability/mach/M0.83 0.83 1.09 0 0.554
set -e
export NUMBA_NUM_THREADS=1
D=$1; M=$2; C=$3; S=$4; I=$5
python3 -c "
import sys; sys.path.insert(0, 'docs/validation/rom_stability')
import numpy as np, training_cfd as t
d = $C + t.signal('holds6', 2460)
np.savetxt('$D/holds6.csv', np.column_stack((5e-4 * np.arange(d.size), d)), delimiter=',',
           header='t,delta_deg', comments='', fmt='%.10g')"
[ -f $D/train_holds6.h5 ] || buzzsim cfd forced --signal $D/holds6.csv --t-end 1.23 --mach $M \
    --alpha -1 --grid coarse -o $D/train_holds6.h5
[ -f $D/rom_holds6.h5 ] || buzzsim rom train $D/train_m081.h5 $D/train_holds6.h5 \
    -o $D/rom_holds6.h5 --input-delays 15 --output-delays 15 --n-monte-carlo 10 --random-state 0
buzzsim cosim --aero rom --rom $D/rom_holds6.h5 --rom-native --mach $M --inertia $I \
    --delta-start $S --t-end 0.5 -o $D/buzz_rom_holds6.h5 --overwrite
