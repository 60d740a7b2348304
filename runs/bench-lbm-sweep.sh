#!/bin/bash
# The LBM kernel sweep the performance notes quote: bench-lbm at n = 64, 128, 192 on 1 and 2 ranks,
# each LBFE_REPEATS times (default 3), as a markdown table of the best and median figures.
#   runs/bench-lbm-sweep.sh                 # results under runs/out/bench-lbm-sweep/
#   LBFE_SIZES="128" LBFE_RANKS="2" LBFE_REPEATS=5 runs/bench-lbm-sweep.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
OUT="$ROOT/runs/out/bench-lbm-sweep"
mkdir -p "$OUT"
for n in ${LBFE_SIZES:-64 128 192}; do
  for np in ${LBFE_RANKS:-1 2}; do
    for r in $(seq 1 "${LBFE_REPEATS:-3}"); do
      mpiexec -n "$np" "$BUILD/lbfe" -options_file "$ROOT/runs/bench-lbm.opts" -n "$n" \
        -output "$OUT/n${n}_np${np}_r${r}" -progress_interval 1000 >/dev/null
    done
  done
done
/usr/bin/python3 - "$OUT" <<'PY'
import json, pathlib, statistics, sys
out = pathlib.Path(sys.argv[1])
rows = {}
for d in sorted(out.glob("n*_np*_r*")):
    s = json.loads((d / "summary.json").read_text())
    if s.get("status") != "completed":
        continue
    f = s["figures"]
    key = (int(s["options"]["n"]), s["mpi_ranks"])
    rows.setdefault(key, []).append(f)
print("| n | ranks | runs | MLUPS best | MLUPS median | triad GB/s | roofline fraction best | median | B/cell |")
print("|---|---|---|---|---|---|---|---|---|")
for (n, np), fs in sorted(rows.items()):
    med = statistics.median
    print(f"| {n} | {np} | {len(fs)} | {max(x['mlups'] for x in fs):.1f} | {med(x['mlups_median'] for x in fs):.1f} | "
          f"{med(x['triad_bandwidth_gbs'] for x in fs):.1f} | {max(x['roofline_fraction'] for x in fs):.3f} | "
          f"{med(x['roofline_fraction_median'] for x in fs):.3f} | {fs[0]['memory_bytes_per_cell']:.0f} |")
PY
