#!/bin/sh
# The second training CFD run of rom_stability.md (six chirps, 6000 steps), after run_free.sh.
# Usage: sh run_training2.sh [PID to wait for]
export NUMBA_NUM_THREADS=1
if [ -n "$1" ]; then while kill -0 "$1" 2>/dev/null; do sleep 10; done; fi
python3 docs/validation/rom_stability/training_cfd.py chirp6 --steps 6000
