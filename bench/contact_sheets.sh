#!/usr/bin/env bash
# Contact sheets of the LOD chains gltf-lod makes for four game assets (issue 8, "Renders"):
# runs `gltf-lod MODEL -o TMP.glb --levels 4` on CesiumMilkTruck, FlightHelmet, SciFiHelmet and
# chr_knight from ../shared/models/gltf and renders L0-L4 of each with bench/render_lods.py into
# docs/lods_<model>.png: five columns (a chain that stops early shows its last level, and the
# label says so), rows front, three-quarter, and three-quarter with the wireframe.
#
# Usage: bash bench/contact_sheets.sh [MODEL...]      (default: all four; e.g. CesiumMilkTruck)
# Environment: GLTF_LOD (default build/gltf-lod), MODELS (default ../shared/models/gltf),
#   OUT (default docs), SIZE (cell size in pixels, default 232: sheets 1160 px wide),
#   RENDER_ARGS (extra render_lods.py options, e.g. --wire), REV (revision named in the header).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
tool=${GLTF_LOD:-$root/build/gltf-lod}
models=${MODELS:-$root/../shared/models/gltf}
out=${OUT:-$root/docs}
size=${SIZE:-232}
python=/usr/bin/python3  # Debian's, with python3-numpy

# name | path below $models | views (one row each)
all=(
  "CesiumMilkTruck|CesiumMilkTruck/glTF/CesiumMilkTruck.gltf|front,3q,3q+wire"
  "FlightHelmet|FlightHelmet/glTF/FlightHelmet.gltf|front,3q,3q+wire"
  "SciFiHelmet|SciFiHelmet/SciFiHelmet.gltf|front,3q,3q+wire"
  "chr_knight|chr_knight/chr_knight.glb|front,3q,3q+wire"
)

[ -x "$tool" ] || { echo "contact_sheets: $tool not found (build it, or set GLTF_LOD)" >&2; exit 2; }
[ -d "$models" ] || { echo "contact_sheets: $models not found (set MODELS)" >&2; exit 2; }
mkdir -p "$out"
tmp=$(mktemp -d /tmp/contact_sheets.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# the header names the sources the tool was built from; REV overrides it (e.g. for a GLTF_LOD
# built elsewhere)
if [ -n "${REV:-}" ]; then
  rev=$REV
else
  rev=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
  if [ -n "$(git -C "$root" status --porcelain --untracked-files=no -- src 2>/dev/null)" ]; then
    rev="$rev, src modified"
  fi
fi

status=0
for entry in "${all[@]}"; do
  IFS='|' read -r name path views <<<"$entry"
  if [ $# -gt 0 ]; then
    wanted=0
    for arg in "$@"; do [ "$arg" = "$name" ] && wanted=1; done
    [ $wanted = 1 ] || continue
  fi
  mkdir -p "$tmp/$name"
  glb=$tmp/$name/$name.glb
  echo "== $name"
  if ! "$tool" "$models/$path" -o "$glb" --levels 4 >"$tmp/$name/tool.log" 2>&1; then
    echo "contact_sheets: gltf-lod failed on $path:" >&2
    cat "$tmp/$name/tool.log" >&2
    status=1
    continue
  fi
  grep -iE 'warning|wrote' "$tmp/$name/tool.log" || true
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  if ! "$python" "$root/bench/render_lods.py" "$glb" "$out/lods_$name.png" --views "$views" --columns 5 \
      --size "$size" --title "$name  gltf-lod --levels 4 ($rev)" ${RENDER_ARGS:-} >"$tmp/$name/render.log"; then
    echo "contact_sheets: render_lods.py failed on $name" >&2
    status=1
    continue
  fi
  grep -v '^  view' "$tmp/$name/render.log"
  awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "rendered in %.1f s\n", b - a }'
done
exit $status
