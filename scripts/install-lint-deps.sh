#!/usr/bin/env bash
# Installs the Debian 12 packages `make lint` needs (clang-tidy 14).
set -euo pipefail
source "$(dirname "$0")/apt-install-missing.sh"
apt_install_missing install-lint-deps clang-tidy
