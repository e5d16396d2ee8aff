#!/bin/bash
# Runs the OpenFOAM cases of of_case.py one after the other (one core); several copies of this
# script may run at once: each case is claimed by an atomic mkdir, so a case runs only once.
#   bash docs/validation/fidelity/of_queue.sh CASE ... (from the repo root)
# ITERS (default 5000): total iterations. MODE=free (default): from the free stream, 1500
# first-order iterations, then second order (of_case.py defaults). MODE=init: the transonic
# formulation, second order from the first iteration, started from buzzsim's steady state of
# the same case and grid (buzzsim_<case>_coarse_q1.checkpoint.h5 of buzzsim_runs.py; waits
# until that run is complete). "continue:<case>" continues an existing case folder.
# LEVEL (default coarse): the grid level (buzzsim_runs.py --level of the init state).
ITERS=${ITERS:-5000}
LEVEL=${LEVEL:-coarse}
MODE=${MODE:-free}
HERE=docs/validation/fidelity
mkdir -p $HERE/runs $HERE/logs
for item in "$@"; do
  name=${item#continue:}
  tag=${name}_${LEVEL}_q1
  mkdir "$HERE/runs/.claim_${tag}" 2>/dev/null || continue
  {
    echo "start $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
    if [ "$item" != "$name" ]; then
      python $HERE/of_case.py "$name" --level "$LEVEL" --iters "$ITERS" --write-every 250 --continue
    elif [ "$MODE" = init ]; then
      res=$HERE/buzzsim_${tag}.h5
      until python -c "import h5py,sys; sys.exit(0 if h5py.File('$res','r').attrs.get('complete') else 1)" 2>/dev/null; do
        sleep 20
      done
      python $HERE/of_case.py "$name" --level "$LEVEL" --iters "$ITERS" --write-every 250 \
        --start 0 --transonic --init-from "$HERE/buzzsim_${tag}.checkpoint.h5"
    else
      python $HERE/of_case.py "$name" --level "$LEVEL" --iters "$ITERS" --write-every 250 --start 1500
    fi
    echo "end $(date -u +%FT%TZ) load $(cut -d' ' -f1-3 /proc/loadavg)"
  } >> "$HERE/logs/${tag}.out" 2>&1
done
