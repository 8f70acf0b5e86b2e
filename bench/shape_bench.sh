#!/usr/bin/env bash
# Issue 18 benchmark: the shape of gltf-lod's levels against gltfpack 1.3 (plain and -sp) and
# meshopt_simplify, over every model in ../shared/models (.glb.gz gunzipped into a temp folder)
# and every sample in samples/. This script runs the programs (gltf-lod with its defaults and
# --levels 4; gltfpack -si 0.5^k -noq -kn -km, k = 1..4, with and without -sp), up to $JOBS at
# once; build/gltflod_shape_bench (bench/shape_metrics_tool.cpp) measures the outputs and writes
# the <!-- shape:begin/end --> section of bench/RESULTS.md. Not part of ctest: a benchmark.
#
# usage: bench/shape_bench.sh [--only STR] [--out FILE] [--build DIR]
#   --only STR   only models whose shown path (samples/..., gltf/..., scans/...) contains STR
#   --out FILE   the results file (default bench/RESULTS.md); "-" for stdout
#   --build DIR  the CMake build folder with GLTFLOD_BUILD_BENCH on (default build/)
#   --note TEXT  an extra line for the section header (repeatable)
#   --lod-arg A  one more argument for gltf-lod (repeatable), for an A/B of an option
# Environment: GLTFLOD_SHARED_MODELS (default ../shared/models), JOBS (default 3), GLTFPACK (a
# gltfpack 1.3 to use instead of installing build/peers/node_modules/.bin/gltfpack from npm).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
out=$root/bench/RESULTS.md
only=""
notes=()
lod_args=()
models=${GLTFLOD_SHARED_MODELS:-$root/../shared/models}
jobs=${JOBS:-3}
command="bench/shape_bench.sh $*"
while [ $# -gt 0 ]; do
  case "$1" in
    --only) only=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --note) notes+=(--note "$2"); shift 2 ;;
    --lod-arg) lod_args+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "shape_bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
done

gltfpack=${GLTFPACK:-$build/peers/node_modules/.bin/gltfpack}
if ! "$gltfpack" -v 2>&1 | grep -q '^gltfpack 1\.3'; then
  echo "installing gltfpack 1.3.0 into $build/peers" >&2
  npm install --silent --no-audit --no-fund --prefix "$build/peers" gltfpack@1.3.0 >&2
  gltfpack=$build/peers/node_modules/.bin/gltfpack
fi
gltfpack_version=$("$gltfpack" -v 2>&1 | head -1)
cmake --build "$build" --target gltf-lod gltflod_shape_bench -j2 >&2

work=$(mktemp -d /tmp/gltflod_shape.XXXXXX)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$work"' EXIT
list=$work/list.tsv
jobfile=$work/jobs.txt
: > "$list"
: > "$jobfile"

n=0
add() {  # shown path
  local shown=$1 path=$2
  if [ -n "$only" ] && [[ "$shown" != *"$only"* ]]; then return; fi
  n=$((n + 1))
  local dir=$work/$(printf '%03d' $n)
  mkdir -p "$dir"
  printf '%s\t%s\t%s\n' "$shown" "$path" "$dir" >> "$list"
  printf '%q %q --levels 4%s -o %q --report %q > %q 2>&1 || echo $? > %q\n' "$build/gltf-lod" "$path" \
    "$(for a in "${lod_args[@]}"; do printf ' %q' "$a"; done)" "$dir/lod.glb" "$dir/report.json" "$dir/lod.log" \
    "$dir/lod.failed" >> "$jobfile"
  # gltfpack reads neither Draco nor meshopt compression: those models get no gltfpack columns.
  local json
  if [[ "$path" == *.gltf ]]; then json=$(cat "$path"); else json=$(head -c 2000000 "$path" | tr -c '[:print:]' '\n'); fi
  if grep -qE 'KHR_draco_mesh_compression|EXT_meshopt_compression|KHR_meshopt_compression' <<< "$json"; then
    echo "the input is Draco- or meshopt-compressed, which gltfpack cannot read" > "$dir/gp.skipped"
    return
  fi
  local k ratio variant
  for k in 1 2 3 4; do
    ratio=$(awk -v k=$k 'BEGIN { printf "%g", 0.5 ^ k }')
    for variant in plain sp; do
      local extra=""
      [ $variant = sp ] && extra="-sp"
      printf '%q -i %q -o %q -si %s -noq -kn -km %s > %q 2>&1 || true\n' "$gltfpack" "$path" "$dir/gp_${variant}_$k.glb" \
        "$ratio" "$extra" "$dir/gp_${variant}_$k.log" >> "$jobfile"
    done
  done
}

for f in $(cd "$root/samples" && ls | sort); do
  case "$f" in *.lod.*) continue ;; *.glb|*.gltf) add "samples/$f" "$root/samples/$f" ;; esac
done
if [ -d "$models" ]; then
  while IFS= read -r rel; do add "gltf/$rel" "$models/gltf/$rel"; done < <(cd "$models/gltf" && find . -type f \( -name '*.glb' -o -name '*.gltf' \) | sed 's|^\./||' | LC_ALL=C sort)
  mkdir -p "$work/gunzip"
  for f in $(cd "$models/scans" && ls | LC_ALL=C sort); do
    case "$f" in
      *.glb) add "scans/$f" "$models/scans/$f" ;;
      *.glb.gz)
        if [ -z "$only" ] || [[ "scans/$f" == *"$only"* ]]; then
          gunzip -c "$models/scans/$f" > "$work/gunzip/${f%.gz}"
          add "scans/$f" "$work/gunzip/${f%.gz}"
        fi ;;
    esac
  done
else
  echo "shape_bench.sh: $models not found: samples only" >&2
fi

echo "$n models, $(wc -l < "$jobfile") program runs, $jobs at once" >&2
start=$(date +%s)
xargs -d '\n' -P "$jobs" -I CMD bash -c CMD < "$jobfile"
runs_s=$(( $(date +%s) - start ))
echo "program runs: ${runs_s} s" >&2

commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
if ! git -C "$root" diff --quiet HEAD -- src cli 2>/dev/null; then commit="$commit (with uncommitted changes in src/ or cli/)"; fi
note="Program runs (gltf-lod and gltfpack, $jobs at once): ${runs_s} s; models: $n"
[ -n "$only" ] && note="$note (--only $only: a partial run)"
outarg=(--out "$out")
[ "$out" = "-" ] && outarg=()
"$build/gltflod_shape_bench" --list "$list" "${outarg[@]}" --command "$command" --commit "$commit" \
  --gltfpack "$gltfpack_version" --note "$note" "${notes[@]}"
