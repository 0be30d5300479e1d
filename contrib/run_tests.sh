#!/usr/bin/env bash
# Builds everything and runs the whole ctest suite; exits non-zero on failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash contrib/build.sh
cd build
ctest --output-on-failure -j"$(nproc)" "$@"
