#!/usr/bin/env bash
# Poise set-up on a fresh Debian 12 machine, as root: installs every Debian package the project needs
# (now and for the whole plan), then configures and builds into ./build with two jobs.
# Idempotent: a second run installs nothing new and rebuilds only what changed.
#   usage: ./scripts/setup.sh [--no-build] [extra cmake -D options...]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config lld git
  # gui
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev libqt6openglwidgets6 qt6-charts-dev libqt6svg6
  libvtk9-dev
  # geometry, statics, learning
  libpcl-dev libfcl-dev libtorch-dev libopenblas0-pthread libassimp-dev libeigen3-dev
  coinor-libclp-dev libboost-graph-dev nlohmann-json3-dev libqhull-dev
  # distributed training: Gloo's headers for c10d's ProcessGroupGloo
  libgloo-dev
  # the simulator round trip: MuJoCo (in-process runs) and urdfdom (the URDF parser the tests use)
  libmujoco-dev liburdfdom-dev
  # tests and benchmarks; clang's libFuzzer and sanitizer runtimes for scripts/hardening.sh
  libgtest-dev libbenchmark-dev clang libclang-rt-14-dev llvm
  # the format check and clang-tidy (scripts/lint.sh)
  clang-format clang-tidy
  # headless rendering
  xvfb xauth x11-apps imagemagick mesa-utils libgl1-mesa-dri fonts-dejavu-core
  # the .deb and its checks (scripts/package.sh): shlibdeps, lintian, manual page, desktop and AppStream validators
  dpkg-dev file groff-base man-db desktop-file-utils appstream shared-mime-info hicolor-icon-theme bash-completion
  lintian libglib2.0-bin
  # the cluster job files' linters and the Kubernetes manifest's parser in its test
  shellcheck yamllint python3-yaml
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${packages[@]}"
else
  echo "setup: all Debian packages present" >&2
fi

if [[ "${1:-}" == "--no-build" ]]; then exit 0; fi

# the "default" preset of CMakePresets.json (build/, RelWithDebInfo, Ninja), two jobs
cmake --preset default "$@"
cmake --build --preset default
