#!/usr/bin/env bash
# End-to-end check of the custom-law example, as a user would do it:
#   1. install a built wetdem tree into a prefix,
#   2. configure and build this folder against that prefix (find_package(wetdem)),
#      producing ./build/wetdem_law_willett.so,
#   3. run recipe.json (which finds `willett` by name through /modules/paths)
#      with the installed wetdem.
#
# usage: run.sh [BUILD_TREE] [PREFIX] [OUT_DIR]
#   BUILD_TREE  a configured and built wetdem tree (default: ../../build)
#   PREFIX      where to install wetdem (default: a new temporary folder)
#   OUT_DIR     output folder of the run, must be new or empty (default: temporary)
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
build_tree=$(cd "${1:-$here/../../build}" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/wetdem-custom-law.XXXXXX")
prefix=${2:-$tmp/prefix}
out=${3:-$tmp/out}

echo "== installing $build_tree into $prefix"
cmake --install "$build_tree" --prefix "$prefix" > "$tmp/install.log"

echo "== building the example against $prefix"
rm -rf "$here/build"  # a build of an earlier run would keep that run's wetdem (its cached wetdem_DIR)
cmake -S "$here" -B "$here/build" -DCMAKE_PREFIX_PATH="$prefix" > "$tmp/configure.log"
cmake --build "$here/build" > "$tmp/build.log"
test -f "$here/build/wetdem_law_willett.so"

unset WETDEM_MODULE_PATH  # the installed wetdem finds its own modules next to its library

echo "== listing the modules the installed wetdem sees from the example folder"
"$prefix/bin/wetdem" modules --path "$here/build" | grep -E "^search path|^  /|willett" || true

echo "== running recipe.json -> $out"
(cd "$here" && "$prefix/bin/wetdem" run recipe.json --out "$out")

test -s "$out/dynamics.csv"
grep -q "$here/build/wetdem_law_willett.so" "$out/run.json"
# the built-in laws must come from the installation, not from the build tree
grep -q "$prefix/lib/wetdem/modules/wetdem_law_hertz.so" "$out/run.json"
echo "== ok: $(($(wc -l < "$out/dynamics.csv") - 1)) rows in $out/dynamics.csv"
tail -n 3 "$out/dynamics.csv"
