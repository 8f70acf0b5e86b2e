#!/usr/bin/env bash
# The Debian packages (run by .ci/run, as root or with sudo): CPack builds, from BUILD_DIR,
# gltf-lod_<version>_<arch>.deb (the tool, the CMake package and gltf_lod_add_lods, the man page)
# and gltf-lod-dev_<version>_<arch>.deb (gltflod.h, the static library and its exported target, in
# the multiarch library folder). Each has a real Maintainer and /usr/share/doc/<package>/copyright
# with the licence and the third-party notice. apt installs both with their dependencies,
# gltf-lod --version runs from PATH, and both are removed again (the -dev package first; removing
# the tool alone would take the -dev package with it, which depends on it).
# Usage: tests/deb_package.sh BUILD_DIR (run from the repository root).
set -euo pipefail
build="$(cd "$1" && pwd)"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
rm -f "$build"/gltf-lod_*.deb "$build"/gltf-lod-dev_*.deb
(cd "$build" && cpack -G DEB > cpack.log) || { cat "$build/cpack.log"; exit 1; }
tool_deb="$(ls "$build"/gltf-lod_*.deb)"
dev_deb="$(ls "$build"/gltf-lod-dev_*.deb)"
arch="$(dpkg-architecture -qDEB_HOST_MULTIARCH)"
for deb in "$tool_deb" "$dev_deb"; do
  package="$(dpkg-deb -f "$deb" Package)"
  dpkg-deb -I "$deb" | grep -E '^ (Package|Version|Depends|Maintainer):'
  # A real maintainer address, and the licence where Debian keeps it.
  maintainer="$(dpkg-deb -f "$deb" Maintainer)"
  case "$maintainer" in
    *@localhost*|"") echo "$package: the Maintainer is not a real address: '$maintainer'"; exit 1 ;;
  esac
  grep -q " \./usr/share/doc/$package/copyright$" <<< "$(dpkg-deb -c "$deb")" || { echo "$package has no /usr/share/doc/$package/copyright"; exit 1; }
done
# What goes where: the tool and the package files in gltf-lod, the library and header in -dev.
need() {  # need DEB PATH...: every path under ./usr/ is in the package
  local deb="$1"; shift
  for path in "$@"; do
    grep -q " \./usr/$path\$" <<< "$(dpkg-deb -c "$deb")" || { echo "$(basename "$deb") lacks /usr/$path"; dpkg-deb -c "$deb"; exit 1; }
  done
}
# The CMake files in lib/cmake, where a LANGUAGES NONE project's find_package looks too.
need "$tool_deb" bin/gltf-lod lib/cmake/gltf-lod/gltf-lodConfig.cmake lib/cmake/gltf-lod/gltf-lodFunctions.cmake \
  share/man/man1/gltf-lod.1
need "$dev_deb" include/gltflod.h "lib/$arch/libgltflod.a" "lib/$arch/gltf-lod/libdraco_no_tinygltf.a" \
  lib/cmake/gltf-lod/gltf-lodLibraryTargets.cmake
! grep -q 'libgltflod\.a\|gltflod\.h' <<< "$(dpkg-deb -c "$tool_deb")" || { echo "gltf-lod holds the library or the header"; exit 1; }
! grep -q ' \./usr/bin/' <<< "$(dpkg-deb -c "$dev_deb")" || { echo "gltf-lod-dev holds a program"; exit 1; }
grep -q "gltf-lod (= $(dpkg-deb -f "$tool_deb" Version))" <<< "$(dpkg-deb -f "$dev_deb" Depends)" || { echo "gltf-lod-dev does not depend on its gltf-lod"; exit 1; }
# Both unpacked into one folder make a working CMake package: examples/cmake (the tool's rules and
# a program linked against gltf-lod::gltflod) builds against it, before anything is installed.
unpacked="$(mktemp -d)"
dpkg-deb -x "$tool_deb" "$unpacked" && dpkg-deb -x "$dev_deb" "$unpacked"
cmake -S examples/cmake -B "$unpacked/build" -DCMAKE_PREFIX_PATH="$unpacked/usr" > "$unpacked/log" 2>&1 &&
  cmake --build "$unpacked/build" >> "$unpacked/log" 2>&1 && "$unpacked/build/example_version" | grep -q '^gltflod 0\.' ||
  { cat "$unpacked/log"; rm -rf "$unpacked"; echo "examples/cmake does not build against the unpacked packages"; exit 1; }
# And an asset-only project (LANGUAGES NONE, no CMAKE_LIBRARY_ARCHITECTURE) finds the tool.
mkdir -p "$unpacked/tree/props" && cp samples/uv_sphere.glb "$unpacked/tree/props/scene.glb"
cmake -S examples/assets -B "$unpacked/assets" -DCMAKE_PREFIX_PATH="$unpacked/usr" -DEXAMPLE_TREE="$unpacked/tree" > "$unpacked/log" 2>&1 &&
  cmake --build "$unpacked/assets" >> "$unpacked/log" 2>&1 && [ -f "$unpacked/assets/lods/props/scene.glb" ] ||
  { cat "$unpacked/log"; rm -rf "$unpacked"; echo "examples/assets (LANGUAGES NONE) does not build against the unpacked packages"; exit 1; }
rm -rf "$unpacked"
[ "${GLTFLOD_DEB_NO_INSTALL:-0}" = 1 ] && { echo "ok: $(basename "$tool_deb") $(basename "$dev_deb") (not installed: GLTFLOD_DEB_NO_INSTALL)"; exit 0; }

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get install -y --no-install-recommends "$tool_deb" "$dev_deb" > "$build/apt.log" 2>&1 || { cat "$build/apt.log"; exit 1; }
trap '$SUDO apt-get remove -y gltf-lod-dev gltf-lod > /dev/null 2>&1 || true' EXIT
[ "$(command -v gltf-lod)" = /usr/bin/gltf-lod ] || { echo "gltf-lod is not on PATH as /usr/bin/gltf-lod"; exit 1; }
gltf-lod --version | grep -q '^gltf-lod 0\.' || { echo "gltf-lod --version failed"; exit 1; }
dpkg -L gltf-lod | grep -q 'cmake/gltf-lod/gltf-lodConfig.cmake$' || { echo "the package has no gltf-lodConfig.cmake"; exit 1; }
grep -q "Apache License, Version 2.0" /usr/share/doc/gltf-lod/copyright || { echo "/usr/share/doc/gltf-lod/copyright has no Draco notice"; exit 1; }
# find_package(gltf-lod COMPONENTS library) finds the installed -dev files and a program links.
tmp="$(mktemp -d)"
cmake -S examples/cmake -B "$tmp/b" -DEXAMPLE_ASSETS="$PWD/samples" > "$tmp/log" 2>&1 && cmake --build "$tmp/b" >> "$tmp/log" 2>&1 ||
  { cat "$tmp/log"; rm -rf "$tmp"; echo "examples/cmake does not build against the installed packages"; exit 1; }
rm -rf "$tmp"
$SUDO apt-get remove -y gltf-lod-dev > "$build/apt.log" 2>&1 || { cat "$build/apt.log"; exit 1; }
[ -x /usr/bin/gltf-lod ] && [ ! -e "/usr/lib/$arch/libgltflod.a" ] || { echo "removing gltf-lod-dev did not leave the tool alone"; exit 1; }
$SUDO apt-get remove -y gltf-lod > "$build/apt.log" 2>&1 || { cat "$build/apt.log"; exit 1; }
[ ! -e /usr/bin/gltf-lod ] || { echo "removing gltf-lod left /usr/bin/gltf-lod"; exit 1; }
trap - EXIT
echo "ok: $(basename "$tool_deb") and $(basename "$dev_deb") install and remove; $(gltf-lod --version 2>/dev/null || echo removed)"
