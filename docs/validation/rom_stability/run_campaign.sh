#!/bin/sh
# The harmonic CFD campaign of rom_stability.md, one CFD process at a time (resumable).
export NUMBA_NUM_THREADS=1
python3 docs/validation/rom_stability/harmonic_cfd.py
python3 docs/validation/rom_stability/harmonic_cfd.py --k 0.45 0.6 --amp 1 3 --subiter 60
