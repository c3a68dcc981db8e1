#!/usr/bin/env bash
# Installs the Debian 12 packages uniat builds against. Idempotent: when every
# package is already installed it only runs dpkg-query and exits.
set -euo pipefail

packages=(
  cmake ninja-build g++ make ccache pkg-config
  libceres-dev          # Ceres 2.1; brings Eigen 3.4, SuiteSparse, glog, gflags
  libeigen3-dev
  libsuitesparse-dev
  libgoogle-glog-dev
  libgflags-dev
  libgeographiclib-dev  # GeographicLib 2.1.2 (find module, no config)
  libgtest-dev          # GoogleTest 1.12 (no gmock)
  libbenchmark-dev      # Google Benchmark
  nlohmann-json3-dev
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
