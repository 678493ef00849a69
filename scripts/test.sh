#!/usr/bin/env bash
# Sets up, builds and runs the test suite — the README's test command: the
# unit tests (ctest), then a sweep on the real engines (Slurm, GNU parallel,
# Snakemake: tests/cluster/run_engines.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-debian.sh --cluster
scripts/build.sh
ctest --test-dir build -j"$(nproc)" --output-on-failure
tests/cluster/run_engines.sh build
