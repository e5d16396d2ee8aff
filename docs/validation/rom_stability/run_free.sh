#!/bin/sh
# Monolithic free-aileron CFD for the buzz-loop comparison of rom_stability.md (after the
# training runs; one CFD at a time). Usage: sh run_free.sh [PID to wait for]
export NUMBA_NUM_THREADS=1
if [ -n "$1" ]; then while kill -0 "$1" 2>/dev/null; do sleep 10; done; fi
D=docs/validation/rom_stability/buzz
mkdir -p $D
for start in 4 2; do
    [ -f $D/mono_M0.82_d$start.h5 ] || buzzsim cfd free --mach 0.82 --alpha -1 --grid coarse \
        --delta-start $start --t-end 0.3 -o $D/mono_M0.82_d$start.h5
done
