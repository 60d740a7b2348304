#!/usr/bin/env bash
# Installs what is missing, builds, and runs the default scene (runs/demo.opts) into runs/out/demo/.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
OUT="$ROOT/runs/out/demo"
NP="${LBFE_NP:-1}"
cd "$ROOT"
echo "demo: $(grep -v '^#' runs/demo.opts | tr '\n' ' ')on $NP rank(s)"
if [[ "$NP" -gt 1 ]]; then
  mpiexec --oversubscribe -n "$NP" "$BUILD/lbfe" -options_file runs/demo.opts -output "$OUT" </dev/null
else
  "$BUILD/lbfe" -options_file runs/demo.opts -output "$OUT" </dev/null
fi
/usr/bin/python3 -m lbfe.report "$OUT"
if [[ -f "$OUT/column.csv" ]]; then
  /usr/bin/python3 -m lbfe.plot "$OUT" && echo "demo: plot $OUT/compression.png"
fi
