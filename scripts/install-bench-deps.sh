#!/usr/bin/env bash
# Installs the Debian 12 packages the BAL comparison (scripts/bench-bal.sh)
# needs besides scripts/install-deps.sh: the sources of Ceres' own examples
# (bundle_adjuster.cc and its helpers, built against the installed Ceres) and
# COLMAP. Idempotent: when every package is already installed it only runs
# dpkg-query and exits.
set -euo pipefail

packages=(
  ceres-solver-doc  # /usr/share/doc/ceres-solver-doc/examples/bundle_adjuster.cc, bal_problem.cc, ...
  colmap            # COLMAP 3.8: `colmap bundle_adjuster`
)

source "$(dirname "$0")/apt-install-missing.sh"
apt_install_missing install-bench-deps "${packages[@]}"
