#!/usr/bin/env bash
# Installs every build and test dependency of the project from Debian bookworm packages.
# Idempotent: packages already installed are skipped, so a second run does nothing.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libprotobuf-dev protobuf-compiler
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev
  libgtest-dev
  libcli11-dev  # the tools' command-line parser (header-only)
  clang libclang-rt-14-dev
  iproute2
  gnuplot-nox  # tacc_experiment and the search-and-rescue pictures
  # The Python package (trainer/python), built and tested against Debian's /usr/bin/python3.
  python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest
  libcpp-httplib-dev  # the live view's web server (tacc_channel/tacc_replay --serve)
  chromium  # the live view's test: the page in headless Chromium (tests/channel_emulator/live)
  openssl  # DDS Security: the per-run CA, certificates and signed documents (launch/dds/make_run_security.sh)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "bootstrap: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "bootstrap: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
