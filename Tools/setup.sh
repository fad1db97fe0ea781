#!/usr/bin/env bash
# Installs every Debian package omnindt needs to build, test and run its SITL.
# Idempotent and fast when nothing is missing: it asks dpkg first and calls apt only for gaps.
set -euo pipefail

packages=(
  build-essential cmake make pkg-config git
  python3 python3-yaml python3-matplotlib python3-numpy
  libeigen3-dev
  libfastrtps-dev libfastcdr-dev libfoonathan-memory-dev fastddsgen fastdds-tools default-jre-headless
  liburdfdom-dev libtinyxml-dev liborocos-kdl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libyaml-cpp-dev
  zlib1g-dev                     # CRC-32 of uploaded sortie plans (lib/sortie) and of the param-file fuzz target
  iproute2 util-linux
  chromium
  clang libclang-rt-14-dev       # make fuzz: clang++, libFuzzer
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
