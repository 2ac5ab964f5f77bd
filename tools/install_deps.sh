#!/usr/bin/env bash
# Installs every Debian 12 package that mechsearch needs to build, test and run, and MuJoCo
# (the version pinned in tools/python_requirements.txt, PyPI's official build: its wheel ships
# libmujoco and the C headers) into the project's own virtual environment, .venv/.
# Idempotent: when everything is present it only checks, in a few seconds.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config git
  # physics: MuJoCo itself comes from PyPI (below), into a virtual environment of Debian's Python
  python3-venv
  # geometry and meshes
  libeigen3-dev libassimp-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  # real meshes for the perception tests (tools/objects/make_real_mesh_set.sh)
  assimp-testmodels
  # headless rendering: EGL through glvnd, Mesa's EGL and llvmpipe for CPU-only machines
  libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  # perception and images
  libopencv-dev
  # CLI, JSON, tests, benchmarks, the formatter the tests check the tree with
  libcli11-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev clang-format
  # optional peer baseline: Bullet 3.24 (mechsearch peer, issue 7)
  libbullet-dev
  # the committed studies keep their trials as trials.jsonl.zst (the report's tests read one)
  zstd
  # the Python package (python/): bindings, the interpreter's headers, arrays, its tests
  pybind11-dev python3-dev python3-numpy python3-pytest
  # mechsearch slurm: the test brings up a single-node Slurm 22.05 with its own munge, and
  # checks the generated scripts with shellcheck
  slurm-wlm munge shellcheck
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
else
  echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# MuJoCo from PyPI into .venv/ (Debian's interpreter, seeing Debian's numpy and pytest), at the
# pinned version; CMake finds its library and headers there (cmake/mechsearch_mujoco.cmake)
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
requirements="$root/tools/python_requirements.txt"
pinned="$(sed -n 's/^mujoco==\([0-9.]*\).*/\1/p' "$requirements")"
# an environment without a working pip (an interrupted creation) is made again
if ! "$venv/bin/python" -s -m pip --version > /dev/null 2>&1; then
  echo "install_deps: making the virtual environment $venv"
  /usr/bin/python3 -m venv --clear --system-site-packages "$venv"
fi
# the pinned version, installed in the environment itself (not a user's or the system's)
have="$("$venv/bin/python" -s -c 'import importlib.metadata as m; print(m.version("mujoco"))' 2>/dev/null || true)"
ls "$venv"/lib/python3*/site-packages/mujoco/libmujoco.so."$pinned" > /dev/null 2>&1 || have=""
if [ "$have" = "$pinned" ]; then
  echo "install_deps: MuJoCo $pinned present in $venv"
else
  echo "install_deps: installing MuJoCo $pinned from PyPI into $venv${have:+ (was $have)}"
  PIP_USER=0 "$venv/bin/python" -s -m pip install --disable-pip-version-check -q -r "$requirements"
fi
