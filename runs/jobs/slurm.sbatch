#!/bin/bash
# lbfe batch job for Slurm. Submit from the source tree (built with runs/test.sh or cmake):
#   sbatch --ntasks=64 --time=02:00:00 --export=ALL,LBFE_OPTS=runs/poiseuille.opts runs/jobs/slurm.sbatch
# Results go to runs/out/<job name>-<job id>/ (summary.json, fields, log_view.txt) unless LBFE_OUTPUT is set.
# Extra lbfe options: LBFE_ARGS="-output_interval 1000".
#SBATCH --job-name=lbfe
#SBATCH --ntasks=4
#SBATCH --time=01:00:00
#SBATCH --output=%x-%j.out
set -euo pipefail
ROOT="${LBFE_ROOT:-$SLURM_SUBMIT_DIR}"
: "${LBFE_OPTS:?set LBFE_OPTS to an options file, e.g. runs/poiseuille.opts}"
OUT="${LBFE_OUTPUT:-$ROOT/runs/out/$SLURM_JOB_NAME-$SLURM_JOB_ID}"
mkdir -p "$OUT"
cd "$ROOT"
# One MPI rank per core; lbfe is not threaded, so bind ranks to cores.
srun --cpu-bind=cores "$ROOT/build/lbfe" -options_file "$LBFE_OPTS" -output "$OUT" \
  -log_view ":$OUT/log_view.txt" ${LBFE_ARGS:-}
