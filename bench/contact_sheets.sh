#!/usr/bin/env bash
# Contact sheets of gltf-lod's LOD chains above gltfpack 1.3 -sp's (issue 18, "Renders"): for each
# model, runs `gltf-lod MODEL -o TMP.glb --levels 4` and
# `gltfpack -i MODEL -o TMP_R.glb -si R -noq -kn -km -sp` at R = 0.5, 0.25, 0.125, 0.0625, and
# renders both with bench/compose_sheets.py (which uses bench/render_lods.py) into
# docs/lods_<model>.png: gltf-lod's L0-L4 in the upper strip (a chain that stops early shows its
# last level, and the label says so), the input and gltfpack's four outputs in the lower strip,
# rows front, three-quarter, and three-quarter with the wireframe (zdm2, a walled game level:
# top, and from 60 degrees up at yaw 35 and 215, since from the side only its outer wall shows and
# a wireframe of 58.8k triangles is black at this size). Each row has one camera for
# both strips, so all ten cells of a row are at the same scale and directly comparable. Every
# column is labelled with the triangles drawn and the count asked (input x 0.5^k); red marks a
# level that stayed more than 10 % above it or did not reduce at all.
#
# Models (from ../shared/models/gltf): RobotExpressive, building-small-c (kenney-city), zdm2,
# CesiumMilkTruck, SciFiHelmet, chr_knight, FlightHelmet.
#
# Usage: bash bench/contact_sheets.sh [MODEL...]      (default: all; e.g. zdm2 chr_knight)
# Environment: GLTF_LOD (default build/gltf-lod), GLTFPACK (a gltfpack 1.3; default
#   build/peers/node_modules/.bin/gltfpack, installed from npm when missing), MODELS (default ../shared/models/gltf),
#   OUT (default docs), SIZE (cell size in pixels, default 232: sheets 1160 px wide),
#   RENDER_ARGS (extra compose_sheets.py options, e.g. --ss 1 or --zoom 2), REV (revision named
#   in the header), KEEP (a directory to keep the gltf-lod and gltfpack outputs in, KEEP/<model>/).
# Timing (2 busy cores): 20-60 s per model; zdm2 (58.8k triangles) ~1 min, most of it gltf-lod.
# When gltfpack cannot read an image it writes a placeholder ("data:...ERR/"); compose_sheets.py
# then draws the input's image, if that can be read (SciFiHelmet's PNGs are absent from
# ../shared/models, so both of its strips are untextured).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
tool=${GLTF_LOD:-$root/build/gltf-lod}
# gltfpack 1.3 from npm, installed into build/peers as bench/shape_bench.sh does, unless GLTFPACK
# names one.
gltfpack=${GLTFPACK:-$root/build/peers/node_modules/.bin/gltfpack}
if [ -z "${GLTFPACK:-}" ] && ! "$gltfpack" -v 2>&1 | grep -q '^gltfpack 1\.3'; then
  echo "installing gltfpack 1.3.0 into $root/build/peers" >&2
  npm install --silent --no-audit --no-fund --prefix "$root/build/peers" gltfpack@1.3.0 >&2
fi
models=${MODELS:-$root/../shared/models/gltf}
out=${OUT:-$root/docs}
size=${SIZE:-232}
python=/usr/bin/python3  # Debian's, with python3-numpy
ratios=(0.5 0.25 0.125 0.0625)

# name | path below $models | views (one row each) | cell size
all=(
  "RobotExpressive|RobotExpressive/RobotExpressive.glb|front,3q,3q+wire|$size"
  "building-small-c|kenney-city/building-small-c.glb|front,3q,3q+wire|$size"
  "zdm2|zdm2/zdm2.glb|top,35:60,215:60|$size"
  "CesiumMilkTruck|CesiumMilkTruck/glTF/CesiumMilkTruck.gltf|front,3q,3q+wire|$size"
  "SciFiHelmet|SciFiHelmet/SciFiHelmet.gltf|front,3q,3q+wire|$size"
  "chr_knight|chr_knight/chr_knight.glb|front,3q,3q+wire|$size"
  "FlightHelmet|FlightHelmet/glTF/FlightHelmet.gltf|front,3q,3q+wire|$size"
)

[ -x "$tool" ] || { echo "contact_sheets: $tool not found (build it, or set GLTF_LOD)" >&2; exit 2; }
[ -x "$gltfpack" ] || command -v "$gltfpack" >/dev/null || { echo "contact_sheets: $gltfpack not found (set GLTFPACK)" >&2; exit 2; }
[ -d "$models" ] || { echo "contact_sheets: $models not found (set MODELS)" >&2; exit 2; }
gpver=$("$gltfpack" -v 2>&1 | head -1 || true)
case $gpver in
  "gltfpack 1.3"*) ;;
  *) echo "contact_sheets: $gltfpack is '$gpver', not gltfpack 1.3 (set GLTFPACK)" >&2; exit 2 ;;
esac
mkdir -p "$out"
tmp=$(mktemp -d /tmp/contact_sheets.XXXXXX)
trap 'rm -rf "$tmp"' EXIT

# the header names the sources the tool was built from (REV overrides it, e.g. for a GLTF_LOD
# built elsewhere) and the binary's modification time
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
  IFS='|' read -r name path views cell <<<"$entry"
  if [ $# -gt 0 ]; then
    wanted=0
    for arg in "$@"; do [ "$arg" = "$name" ] && wanted=1; done
    [ $wanted = 1 ] || continue
  fi
  mkdir -p "$tmp/$name"
  glb=$tmp/$name/$name.glb
  echo "== $name"
  start=$(date +%s.%N)
  built=$(date -u -r "$tool" +%Y-%m-%dT%H:%MZ)  # the binary may be rebuilt between models
  if ! "$tool" "$models/$path" -o "$glb" --levels 4 >"$tmp/$name/tool.log" 2>&1; then
    echo "contact_sheets: gltf-lod failed on $path:" >&2
    cat "$tmp/$name/tool.log" >&2
    status=1
    continue
  fi
  grep -iE 'warning|wrote' "$tmp/$name/tool.log" || true
  peers=()
  for r in "${ratios[@]}"; do
    gp=$tmp/$name/gltfpack_$r.glb
    if ! "$gltfpack" -i "$models/$path" -o "$gp" -si "$r" -noq -kn -km -sp >"$tmp/$name/gltfpack_$r.log" 2>&1; then
      echo "contact_sheets: gltfpack -si $r failed on $path:" >&2
      cat "$tmp/$name/gltfpack_$r.log" >&2
      status=1
      continue 2
    fi
    sed "s/^/gltfpack -si $r: /" "$tmp/$name/gltfpack_$r.log" | sort -u | head -3
    peers+=("$gp")
  done
  # shellcheck disable=SC2086
  if ! "$python" "$root/bench/compose_sheets.py" "$glb" "$out/lods_$name.png" --input "$models/$path" \
      --peer "$(IFS=,; echo "${peers[*]}")" --ratios "$(IFS=,; echo "${ratios[*]}")" \
      --views "$views" --size "$cell" --title "$name  ($path)" \
      --ours-label "gltf-lod --levels 4 ($rev; binary of $built)" \
      --peer-label "$gpver -sp  (-si R -noq -kn -km)" ${RENDER_ARGS:-} >"$tmp/$name/render.log"; then
    echo "contact_sheets: compose_sheets.py failed on $name" >&2
    status=1
    continue
  fi
  grep -v '^  view' "$tmp/$name/render.log"
  if [ -n "${KEEP:-}" ]; then mkdir -p "$KEEP" && rm -rf "${KEEP:?}/$name" && cp -r "$tmp/$name" "$KEEP/"; fi
  awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "done in %.1f s\n", b - a }'
done
exit $status
