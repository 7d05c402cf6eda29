#!/usr/bin/env bash
# Installs what hvss needs on Debian 12 from Debian's own packages, and nothing else.
# Idempotent: packages already present are left alone; says what it installs.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config   # toolchain
  libeigen3-dev                                  # linear algebra
  libfcl-dev                                     # collision detection (FCL 0.7)
  cyclonedds-dev cyclonedds-tools libddsc0debian # DDS (idlc comes with the tools)
  libprotobuf-dev protobuf-compiler              # scene files and wire payloads
  zlib1g-dev                                     # CRC-32 of the durable trace records
  libpugixml-dev                                 # XML parser of the VTK .vtu mesh reader
  libspdlog-dev libcli11-dev nlohmann-json3-dev  # logging, command lines, JSON output
  libgtest-dev libgmock-dev libbenchmark-dev     # tests and benchmarks
  clang-14 libclang-rt-14-dev                    # libFuzzer targets (tests/fuzz)
  python3-matplotlib                             # charts in docs/ (bench/plots)
  iproute2                                       # network namespaces in the tests
  openssl                                        # test PKI for DDS Security (deploy/security)
  libwebsockets-dev libjs-three                  # hvss-view: HTTP + WebSocket, three.js (page)
  chromium                                       # hvss-view's browser tests (headless)
  libbullet-dev                                  # optional: Bullet, for `hvss-bench peer`
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install packages" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
