#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite: unit, mpi (2 ranks), validation,
# python. Extra arguments go to ctest (e.g. -L unit, -R poiseuille).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$BUILD"
ctest --output-on-failure -j"$JOBS" --timeout 900 "$@" </dev/null
