#!/usr/bin/env bash
# gltf-lod outputs in real glTF clients (run by .ci/run after ctest): BUILD_DIR/gltf-lod writes the
# bundled samples and a few corpus models three ways (plain, --draco, --meshopt --quantize) into a
# temporary folder, and tests/clients/run.mjs loads each in Babylon.js and three.js in headless
# Chromium (/usr/bin/chromium, Debian's package chromium, which .ci/run installs). The npm packages
# are installed with `npm ci` from tests/clients/package-lock.json into tests/clients/node_modules.
# Then tests/clients/gltf_transform.mjs runs a few plain outputs through glTF-Transform (npm) with
# clients/gltf-transform-msft-lod.js. Exits non-zero on any failure; each failing line names the
# file, the client and the check.
# Usage: tests/clients.sh BUILD_DIR [--dump DIR] [--contact NAME:VARIANT:OUT.png] [--picture NAME:OUT.png] (from anywhere)
#        tests/clients.sh --install   (only the npm ci; .ci/run does it while ctest runs)
# The corpus (../shared/models beside the repository, or $GLTFLOD_SHARED_MODELS) is skipped with a
# message when absent, unless GLTFLOD_REQUIRE_CORPUS=1.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
clients="$root/tests/clients"
[ $# -ge 1 ] || { echo "usage: tests/clients.sh BUILD_DIR [--dump DIR] [--contact NAME:VARIANT:OUT.png] [--picture NAME:OUT.png] | --install"; exit 2; }

# npm ci once per lock file: node_modules/.gltflod-lock is a copy of the lock it was installed from.
if ! cmp -s "$clients/package-lock.json" "$clients/node_modules/.gltflod-lock" 2> /dev/null; then
  (cd "$clients" && npm ci --silent --no-audit --no-fund)
  cp "$clients/package-lock.json" "$clients/node_modules/.gltflod-lock"
fi
[ "$1" != --install ] || exit 0

build="$(cd "$1" && pwd)"
shift
tool="$build/gltf-lod"
[ -x "$tool" ] || { echo "clients: $tool is not built"; exit 1; }
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || { echo "clients: ${CHROMIUM:-/usr/bin/chromium} is missing (apt-get install chromium)"; exit 1; }

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# name and input; the corpus models are small (each under 0.6 MB, under 5,000 triangles) so that
# CI stays fast: a textured multi-material .gltf with a shared mesh, a low-poly game prop of 18
# primitives, a voxel character, and a Draco input.
inputs=()
for f in "$root"/samples/*.glb "$root/samples/two_materials.gltf"; do inputs+=("$f"); done
models="${GLTFLOD_SHARED_MODELS:-$root/../shared/models}"
corpus=(gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf gltf/kenney/alien.glb gltf/chr_knight/chr_knight.glb
  gltf/Box_Draco/glTF-Binary/Box_Draco.glb)
if [ -d "$models" ]; then
  for f in "${corpus[@]}"; do
    if [ -f "$models/$f" ]; then inputs+=("$models/$f")
    elif [ "${GLTFLOD_REQUIRE_CORPUS:-}" = 1 ]; then echo "clients: $models/$f is absent"; exit 1
    else echo "clients: skipping $f (absent from $models)"; fi
  done
elif [ "${GLTFLOD_REQUIRE_CORPUS:-}" = 1 ]; then
  echo "clients: the corpus $models is absent, and GLTFLOD_REQUIRE_CORPUS=1 requires it"; exit 1
else
  echo "clients: skipping the corpus models ($models is absent)"
fi

for v in plain draco meshopt; do
  case $v in plain) flags=() ;; draco) flags=(--draco) ;; meshopt) flags=(--meshopt --quantize) ;; esac
  mkdir -p "$tmp/$v"
  "$tool" --levels 3 "${flags[@]}" --out-dir "$tmp/$v" --format glb "${inputs[@]}" > "$tmp/$v.log" 2>&1 ||
    { cat "$tmp/$v.log"; echo "clients: gltf-lod --levels 3 ${flags[*]} failed"; exit 1; }
done

for f in "${inputs[@]}"; do
  base="$(basename "$f")"; name="${base%.*}"
  printf '%s\t%s\tplain=%s\tdraco=%s\tmeshopt=%s\n' "$name" "$f" "$tmp/plain/$name.glb" "$tmp/draco/$name.glb" "$tmp/meshopt/$name.glb"
done > "$tmp/cases.tsv"

# The switching-distance test (run.mjs --distances, clients/*-msft-lod.js): uv_sphere made 5 m and
# 0.3 m across by a scaling root node, each with --levels 3 and its --report, both checked by the
# Khronos validator (tests/validate.mjs; skipped without it unless GLTFLOD_REQUIRE_VALIDATOR=1).
mkdir -p "$tmp/dist"
: > "$tmp/distances.tsv"
for size in 5 0.3; do
  name="uv_sphere_${size}m"
  scale="$(node "$clients/scaled_asset.mjs" "$root/samples/uv_sphere.glb" "$tmp/dist/$name.in.glb" "$size")"
  "$tool" --levels 3 -q "$tmp/dist/$name.in.glb" -o "$tmp/dist/$name.glb" --report "$tmp/dist/$name.json" > "$tmp/dist.log" 2>&1 ||
    { cat "$tmp/dist.log"; echo "clients: gltf-lod --levels 3 on $name failed"; exit 1; }
  printf '%s\t%s\t%s\t%s\n' "$name" "$scale" "$tmp/dist/$name.glb" "$tmp/dist/$name.json" >> "$tmp/distances.tsv"
done
# validate WHAT FILE...: the Khronos validator on FILE..., skipped (with a message) when it is not
# installed, unless GLTFLOD_REQUIRE_VALIDATOR=1.
validate() {
  local what="$1" rc=0
  shift
  node "$root/tests/validate.mjs" "$@" || rc=$?
  if [ $rc = 3 ] && [ "${GLTFLOD_REQUIRE_VALIDATOR:-}" != 1 ]; then echo "clients: skipping the validator (gltf-validator not found)"
  elif [ $rc != 0 ]; then echo "clients: $what fail the validator"; return 1; fi
}
validate "the distance test's files" "$tmp/dist"/*.glb

# --emit nodes (run.mjs --nodes): the samples and the corpus models written with the levels as
# hidden sibling nodes; Babylon.js must draw exactly LOD0 of each mesh, three.js (which does not read
# KHR_node_visibility) every level, as the README says.
mkdir -p "$tmp/nodes"
"$tool" --levels 3 --emit nodes --out-dir "$tmp/nodes" --format glb "${inputs[@]}" > "$tmp/nodes.log" 2>&1 ||
  { cat "$tmp/nodes.log"; echo "clients: gltf-lod --levels 3 --emit nodes failed"; exit 1; }
: > "$tmp/nodes.tsv"
for f in "${inputs[@]}"; do
  base="$(basename "$f")"; name="${base%.*}"
  printf '%s\t%s\n' "$name" "$tmp/nodes/$name.glb" >> "$tmp/nodes.tsv"
done
validate "the --emit nodes outputs" "$tmp/nodes"/*.glb

status=0
node "$clients/run.mjs" "$tmp/cases.tsv" --canary uv_sphere --distances "$tmp/distances.tsv" --nodes "$tmp/nodes.tsv" "$@" || status=1

# glTF-Transform with clients/gltf-transform-msft-lod.js (tests/clients/gltf_transform.mjs): plain
# outputs of three samples and, when present, one corpus model through dedup, prune, draco, meshopt
# and a texture resize; what it writes must pass the validator.
gt_inputs=()
for name in uv_sphere two_materials CesiumMilkTruck panel_cutout; do
  [ ! -f "$tmp/plain/$name.glb" ] || gt_inputs+=("$tmp/plain/$name.glb")
done
node "$clients/gltf_transform.mjs" "$tmp/gltf-transform" "${gt_inputs[@]}" || status=1
validate "glTF-Transform's outputs" "$tmp/gltf-transform"/*.glb || status=1
exit $status
