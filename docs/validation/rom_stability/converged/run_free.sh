#!/bin/sh
# Monolithic free-aileron CFD of the converged-sub-iteration campaign (converged/README.md):
# M 0.82, alpha -1, Euler coarse, I_H 0.554, released from 4 and 2 deg, limiter
# van_albada_smooth, up to 100 sub-iterations (stop at 3 orders), 0.3 s.
# Usage: sh docs/validation/rom_stability/converged/run_free.sh [4|2 ...]
export NUMBA_NUM_THREADS=1
D=docs/validation/rom_stability/converged/buzz
mkdir -p $D
for start in ${*:-4 2}; do
    [ -f $D/mono_M0.82_d$start.h5 ] || buzzsim cfd free --mach 0.82 --alpha -1 --grid coarse \
        --delta-start $start --t-end 0.3 --limiter van_albada_smooth --subiter 100 \
        -o $D/mono_M0.82_d$start.h5
done
