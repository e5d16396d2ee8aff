#!/bin/sh
# The training CFD runs of rom_stability.md, after the harmonic campaign (one CFD at a time).
# Usage: sh run_training.sh [PID to wait for]
export NUMBA_NUM_THREADS=1
if [ -n "$1" ]; then while kill -0 "$1" 2>/dev/null; do sleep 10; done; fi
python3 docs/validation/rom_stability/training_cfd.py chirp aprbs_d0 aprbs_chirp
