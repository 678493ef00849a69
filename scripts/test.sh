#!/usr/bin/env bash
# Sets up, builds and runs the test suite — the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh
scripts/build.sh
ctest --test-dir build -j"$(nproc)" --output-on-failure
