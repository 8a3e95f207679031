#!/usr/bin/env bash
# Installs every Debian 12 package the build, the tests, the benchmarks and the
# cross builds need. Idempotent: packages already present are left alone.
set -euo pipefail

if [ "$(id -u)" -ne 0 ]; then
  exec sudo "$0" "$@"
fi

host_packages=(
  build-essential cmake ninja-build pkg-config
  libsimde-dev libeigen3-dev libpng-dev libcli11-dev libmatio-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  libopencv-dev libyaml-cpp-dev libturbojpeg0-dev libcamera-dev libsystemd-dev libtomlplusplus-dev
  clang libclang-rt-14-dev curl xz-utils
  crossbuild-essential-arm64 crossbuild-essential-armhf qemu-user
)
# The VM tests' emulator, without its desktop and firmware recommends.
lean_packages=(qemu-system-x86 cpio)
target_packages=(libpng-dev:arm64 zlib1g-dev:arm64 libyaml-cpp0.7:arm64 libturbojpeg0-dev:arm64 libcamera-dev:arm64
  libsystemd-dev:arm64
  libpng-dev:armhf zlib1g-dev:armhf libyaml-cpp0.7:armhf libturbojpeg0-dev:armhf libcamera-dev:armhf
  libsystemd-dev:armhf)
# The configuration's parser (toml++, header-only in the build) for the cross builds too.
target_packages+=(libtomlplusplus-dev:arm64 libtomlplusplus-dev:armhf)

missing() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || echo "$p"
  done
}

need_arch=0
for arch in arm64 armhf; do
  if ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
    dpkg --add-architecture "$arch"
    need_arch=1
  fi
done

todo=($(missing "${host_packages[@]}" "${target_packages[@]}"))
lean_todo=($(missing "${lean_packages[@]}"))
if [ "${#todo[@]}" -eq 0 ] && [ "${#lean_todo[@]}" -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi
stamp=/var/lib/apt/periodic/stereohand-update
if [ "$need_arch" -eq 1 ] || [ ! -f "$stamp" ]; then
  apt-get update -q
  mkdir -p "$(dirname "$stamp")" && touch "$stamp"
fi
if [ "${#todo[@]}" -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-remove "${todo[@]}"
fi
if [ "${#lean_todo[@]}" -gt 0 ]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-remove --no-install-recommends "${lean_todo[@]}"
fi
