# Shared by demo.sh and test.sh: set-up, configure and build. Source it, don't run it.
# Sets ROOT (the source tree) and BUILD (the build directory, default ROOT/build).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${LBFE_BUILD_DIR:-$ROOT/build}"
JOBS="${LBFE_JOBS:-$(nproc)}"

bash "$ROOT/runs/setup.sh"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE="${LBFE_BUILD_TYPE:-Release}" ${LBFE_CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD" -j"$JOBS"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export PYTHONPATH="$ROOT/python${PYTHONPATH:+:$PYTHONPATH}"
