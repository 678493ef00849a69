#!/usr/bin/env bash
# End-to-end check of the custom-integrator example, as a user would do it:
#   1. install a built wetdem tree into a prefix,
#   2. configure and build this folder against that prefix (find_package(wetdem)),
#      producing ./build/wetdem_integrator_damped_verlet.so,
#   3. run recipe.json with it, and again with damping 0 and with the built-in
#      velocity_verlet: without drag the two give the same bits; with the drag
#      the kinetic energy ends lower.
#
# usage: run.sh [BUILD_TREE] [PREFIX] [OUT_DIR]
#   BUILD_TREE  a configured and built wetdem tree (default: ../../build)
#   PREFIX      where to install wetdem (default: a new temporary folder)
#   OUT_DIR     folder for the three runs' folders (default: temporary)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build_tree=$(cd "${1:-$here/../../build}" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/wetdem-custom-integrator.XXXXXX")
prefix=${2:-$tmp/prefix}
out=${3:-$tmp/out}

echo "== installing $build_tree into $prefix"
cmake --install "$build_tree" --prefix "$prefix" > "$tmp/install.log"

echo "== building the example against $prefix"
rm -rf "$here/build"  # a build of an earlier run would keep that run's wetdem (its cached wetdem_DIR)
cmake -S "$here" -B "$here/build" -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/configure.log"
cmake --build "$here/build" > "$tmp/build.log"
test -f "$here/build/wetdem_integrator_damped_verlet.so"

unset WETDEM_MODULE_PATH  # the installed wetdem finds its own modules next to its library
run() {  # run NAME [--set ...]
  local name=$1
  shift
  (cd "$here" && "$prefix/bin/wetdem" run recipe.json --out "$out/$name" -q "$@")
}
echo "== running recipe.json (damping 1e5 1/s), then damping 0, then velocity_verlet -> $out"
run damped
run undamped --set /integrator/damping=0
run verlet --set '/integrator={"name":"velocity_verlet"}'

grep -q "$here/build/wetdem_integrator_damped_verlet.so" "$out/damped/run.json"
cmp "$out/undamped/dynamics.csv" "$out/verlet/dynamics.csv"
echo "== ok: damping 0 gives velocity_verlet's bits"
ek() { tail -n 1 "$1/dynamics.csv" | cut -d, -f4; }
awk -v d="$(ek "$out/damped")" -v v="$(ek "$out/verlet")" 'BEGIN {
  printf "final kinetic energy: damped %s J, velocity_verlet %s J\n", d, v
  exit !(d < 0.5 * v) }'
echo "== ok: the drag took out kinetic energy"
