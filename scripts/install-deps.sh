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
  clang                 # clang 14, for the fuzzing build (make fuzz, build-fuzz/)
  libclang-rt-14-dev    # its compiler-rt: libFuzzer (-fsanitize=fuzzer), ASan, UBSan
)

source "$(dirname "$0")/apt-install-missing.sh"
apt_install_missing install-deps "${packages[@]}"
