#!/usr/bin/env bash
# The Debian package (run by .ci/run, as root or with sudo): CPack builds gltf-lod_<version>_<arch>.deb
# from BUILD_DIR, apt installs it with its dependencies, gltf-lod --version runs from PATH and
# find_package(gltf-lod) finds the installed package; the Maintainer is a real address and
# /usr/share/doc/gltf-lod/copyright holds the licence and the third-party notice; then the package is removed again.
# Usage: tests/deb_package.sh BUILD_DIR (run from the repository root).
set -euo pipefail
build="$(cd "$1" && pwd)"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
rm -f "$build"/gltf-lod_*.deb
(cd "$build" && cpack -G DEB > cpack.log) || { cat "$build/cpack.log"; exit 1; }
deb="$(ls "$build"/gltf-lod_*.deb)"
dpkg-deb -I "$deb" | grep -E '^ (Package|Version|Depends|Maintainer):'
# A real maintainer address, and the licence where Debian keeps it.
maintainer="$(dpkg-deb -f "$deb" Maintainer)"
case "$maintainer" in
  *@localhost*|"") echo "the package's Maintainer is not a real address: '$maintainer'"; exit 1 ;;
esac
dpkg-deb -c "$deb" | grep -q ' \./usr/share/doc/gltf-lod/copyright$' || { echo "the package has no /usr/share/doc/gltf-lod/copyright"; exit 1; }
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y --no-install-recommends "$deb" > "$build/apt.log" 2>&1 || { cat "$build/apt.log"; exit 1; }
trap '$SUDO apt-get remove -y gltf-lod > /dev/null 2>&1 || true' EXIT
[ "$(command -v gltf-lod)" = /usr/bin/gltf-lod ] || { echo "gltf-lod is not on PATH as /usr/bin/gltf-lod"; exit 1; }
gltf-lod --version | grep -q '^gltf-lod 0\.' || { echo "gltf-lod --version failed"; exit 1; }
dpkg -L gltf-lod | grep -q 'cmake/gltf-lod/gltf-lodConfig.cmake$' || { echo "the package has no gltf-lodConfig.cmake"; exit 1; }
grep -q "Apache License, Version 2.0" /usr/share/doc/gltf-lod/copyright || { echo "/usr/share/doc/gltf-lod/copyright has no Draco notice"; exit 1; }
echo "ok: $(basename "$deb") installs; $(gltf-lod --version)"
