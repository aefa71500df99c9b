#!/usr/bin/env bash
# Installs everything lumen_cpp needs on a fresh Debian 12 or 13 machine (as root, or with sudo):
# the Debian packages (compilers, Embree, GLM, tinygltf, ...), a virtual environment in .venv,
# and the package built from this checkout (the Python module lumen_cpp and the `lumen` binary in
# .venv/bin). Re-running it rebuilds incrementally (build/setup keeps the CMake build).
#   bash scripts/setup.sh          # to render
#   bash scripts/setup.sh --test   # also the test tools (pytest, trimesh, Dask, mypy) and the C++ unit tests
#   bash scripts/setup.sh --peer   # also the OpenGL peer (Mesa llvmpipe through moderngl) for
#                                  # python -m lumen_cpp bench --peer
set -euo pipefail
cd "$(dirname "$0")/.."

with_tests=0
with_peer=0
for arg in "$@"; do
  case "$arg" in
    --test) with_tests=1 ;;
    --peer) with_peer=1 ;;
    *) echo "setup: unknown option $arg (known: --test, --peer)" >&2; exit 2 ;;
  esac
done

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi

packages=(build-essential cmake ninja-build pkg-config python3-dev python3-venv
          libembree-dev libglm-dev nlohmann-json3-dev libtinyobjloader-dev libtinygltf-dev libstb-dev
          libcli11-dev libtbb-dev libopenexr-dev)
[ "$with_tests" = 1 ] && packages+=(libgtest-dev)
[ "$with_peer" = 1 ] && packages+=(libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

python=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$python" -m venv .venv
fi
pip=(.venv/bin/python -m pip install -q --disable-pip-version-check)
"${pip[@]}" "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.24"
# The test tools: pytest, tqdm (render(progress=True)), OpenEXR (reads the .exr files back),
# trimesh (from_trimesh), Dask (render_many on a local cluster), matplotlib (chart, atlas) and mypy (the stub and the types,
# tests/python/test_typing.py, about 10 s).
[ "$with_tests" = 1 ] && "${pip[@]}" "pytest>=7" "tqdm>=4.62" "OpenEXR>=3.3" "trimesh>=4" "dask[distributed]>=2024.1" \
  "mypy>=2.4" "matplotlib>=3.7"
[ "$with_peer" = 1 ] && "${pip[@]}" moderngl glcontext

# No build isolation and a fixed build folder: a second run only recompiles what changed.
"${pip[@]}" --no-build-isolation -Cbuild-dir=build/setup \
  -Ccmake.define.LUMEN_BUILD_TESTS=$([ "$with_tests" = 1 ] && echo ON || echo OFF) .
echo "setup: done (.venv/bin/lumen, .venv/bin/python -c 'import lumen_cpp')"
