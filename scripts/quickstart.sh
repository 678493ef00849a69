#!/usr/bin/env bash
# Sets up, builds and runs the small default recipe — the README's first command.
# Results go to runs/quick (or the folder given as first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/quick}"
scripts/setup-debian.sh
scripts/build.sh
if [ -e "$out" ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
  echo "quickstart: $out exists; resuming it (delete it to start afresh)"
  exec build/bin/wetdem run --resume "$out" --threads "$(nproc)"
fi
exec build/bin/wetdem run recipes/quick.json --out "$out" --threads "$(nproc)"
