#!/bin/bash
# lbfe batch job for PBS Pro / Torque. Submit from the source tree:
#   qsub -l select=2:ncpus=32:mpiprocs=32 -l walltime=02:00:00 -v LBFE_OPTS=runs/poiseuille.opts runs/jobs/pbs.sh
# Results go to runs/out/<job id>/ unless LBFE_OUTPUT is set; extra options in LBFE_ARGS.
#PBS -N lbfe
#PBS -l select=1:ncpus=4:mpiprocs=4
#PBS -l walltime=01:00:00
#PBS -j oe
set -euo pipefail
ROOT="${LBFE_ROOT:-$PBS_O_WORKDIR}"
: "${LBFE_OPTS:?set LBFE_OPTS to an options file, e.g. runs/poiseuille.opts}"
OUT="${LBFE_OUTPUT:-$ROOT/runs/out/${PBS_JOBID%%.*}}"
mkdir -p "$OUT"
cd "$ROOT"
mpiexec -n "$(wc -l <"$PBS_NODEFILE")" "$ROOT/build/lbfe" -options_file "$LBFE_OPTS" -output "$OUT" \
  -log_view ":$OUT/log_view.txt" ${LBFE_ARGS:-}
