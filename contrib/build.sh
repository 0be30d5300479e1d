#!/usr/bin/env bash
# Installs missing packages, configures (Release) and builds pfem_cut in build/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash contrib/install_dependencies.sh
[ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
