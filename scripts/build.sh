#!/usr/bin/env bash
# Configure (once) and build the custom LAMMPS with USER-BLOODLB into build/ (build/lmp).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
build="${BUILD_DIR:-$top/build}"
tree=$(bash "$top/scripts/get-lammps.sh")
jobs="${JOBS:-$(nproc)}"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
if [ ! -f "$build/CMakeCache.txt" ] || ! grep -q "^LAMMPS_SOURCE_TREE:PATH=$tree\$" "$build/CMakeCache.txt"; then
  # BLOODLB_CMAKE_ARGS: extra configure options (make sanitize: -DBLOODLB_SANITIZE=ON)
  cmake -S "$top" -B "$build" -DLAMMPS_SOURCE_TREE="$tree" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" \
    ${BLOODLB_CMAKE_ARGS:-} >"$build.configure.log" 2>&1 ||
    { cat "$build.configure.log"; exit 1; }
fi
cmake --build "$build" -j "$jobs"
