#!/usr/bin/env bash
# Install dependencies, configure (Release) and build drcmpc into build/.
# Works from any directory. Extra CMake configure arguments: CMAKE_ARGS="-DFOO=ON ..."
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

bash scripts/install-deps.sh
bash scripts/dashboard-deps.sh

# CMAKE_ARGS is split on whitespace on purpose (several -D options in one variable).
read -r -a extra_cmake_args <<<"${CMAKE_ARGS:-}"

# Re-running the configure step every time is cheap and picks up changed CMakeLists.txt
# files and new CMAKE_ARGS; cmake only regenerates what changed.
echo "== configure (cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-})"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${extra_cmake_args[@]}"

echo "== build (-j$(nproc))"
cmake --build build -j"$(nproc)"
