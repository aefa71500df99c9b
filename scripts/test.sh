#!/usr/bin/env bash
# Runs every test: the C++ unit tests (ctest, built by `scripts/setup.sh --test`) and the Python
# tests (pytest), then the C++ tests under ASan + UBSan. Fails when any test fails.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
ctest --test-dir build/setup --output-on-failure -j2
.venv/bin/python -m pytest -q tests/python

# The C++ tests again under AddressSanitizer + UndefinedBehaviorSanitizer (LUMEN_SANITIZE,
# tests/fuzz/README.md); incremental after the first build. Unoptimised (Debug): on 2 cores it
# built in 157 s and ran in 35 s, where Release (the default) took 682 s and 19 s.
cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DLUMEN_SANITIZE=ON -DLUMEN_BUILD_TESTS=ON \
  -DLUMEN_BUILD_PYTHON=OFF > /dev/null
cmake --build build/asan -j2
UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build/asan --output-on-failure -j2
