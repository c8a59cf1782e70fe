#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   bash tools/setup.sh demo   install what is missing, build, BVH figures + depth image of builtin:cornell
#   bash tools/setup.sh test   install what is missing, build (warnings are errors), run ctest
set -euo pipefail
mode=${1:-demo}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

pkgs="build-essential cmake pkg-config libosmesa6-dev libegl-dev libgl-dev libegl-mesa0
libgl1-mesa-dri libembree-dev libtinygltf-dev nlohmann-json3-dev libstb-dev libopenexr-dev
libopenimageio-dev openimageio-tools glslang-tools python3-numpy python3-matplotlib
assimp-testmodels clang libclang-rt-14-dev"
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  sudo_cmd=""; [ "$(id -u)" = 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends $missing
fi

jobs=$(nproc)
case "$mode" in
  demo)
    cmake --preset release >/dev/null
    cmake --build --preset release -j "$jobs"
    mkdir -p out
    ./build/release/ropetrace bvh builtin:cornell
    ./build/release/ropetrace render builtin:cornell --size 640x360 --spp 64 --bounces 2 \
      -o out/cornell.png -o out/cornell.exr --stats out/cornell.json
    echo "setup: wrote out/cornell.png, out/cornell.exr (RGB + AOVs) and out/cornell.json"
    ;;
  test)
    cmake --preset ci >/dev/null
    cmake --build --preset ci -j "$jobs"
    cd build/ci
    ctest --output-on-failure -j "$jobs" --timeout 600
    ;;
  *)
    echo "usage: bash tools/setup.sh demo|test" >&2
    exit 2
    ;;
esac
