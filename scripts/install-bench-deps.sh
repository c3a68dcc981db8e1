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

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi

echo "install-bench-deps: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
