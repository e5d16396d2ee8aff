#!/bin/sh
# The converged-sub-iteration campaign of converged/README.md (issue 19, "the quality of the
# training CFD"): the forced harmonic reference and the chirp8l training CFD with the
# differentiable van Albada limiter and up to 100 sub-iterations (stop at 3 orders).
# Usage: sh docs/validation/rom_stability/converged/run_campaign.sh harmonic|training
# (the two parts run on one core each; training needs harmonic/equilibrium.h5 first)
export NUMBA_NUM_THREADS=1
D=docs/validation/rom_stability
NUM="--limiter van_albada_smooth --subiter 100 --subiter-drop 3"
case "$1" in
harmonic) python3 $D/harmonic_cfd.py $NUM --out $D/converged/harmonic ;;
training)
  while [ ! -f $D/converged/harmonic/equilibrium.h5 ]; do sleep 10; done
  python3 $D/training_cfd.py chirp8l --steps 8000 --folder $D/converged $NUM ;;
*) echo "usage: run_campaign.sh harmonic|training" >&2; exit 2 ;;
esac
