#!/usr/bin/env bash
# Builds what is missing and runs the main scene.
set -euo pipefail
cd "$(dirname "$0")/.."
bash contrib/build.sh
./build/pfem_cut prm/cut2d.prm
