#!/usr/bin/env bash
# End-to-end benchmark: gltf-lod (default: 3 levels at ratio 0.5) on every sample and every model
# in ../shared/models, beside gltfpack 0.18 making one level (-si 0.5) of the same file, in the
# same run. Median of RUNS wall-clock times; output sizes in bytes. gltfpack quantizes vertex
# attributes by default, so it is also run with -noq (no quantization) for a like-for-like size.
# Writes its table into bench/RESULTS.md between <!-- pipeline:begin/end --> markers (the
# simplifier benchmark keeps that block when it rewrites the file).
# Usage: bash bench/bench_pipeline.sh [RUNS]   (needs build/gltf-lod and gltfpack on PATH)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
lod=build/gltf-lod
models=../shared/models
command -v gltfpack > /dev/null || { echo "gltfpack not found (apt-get install gltfpack)" >&2; exit 1; }
[ -x "$lod" ] || { echo "$lod not built (bash scripts/setup)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

inputs=(samples/*.glb samples/*.gltf)
if [ -d "$models" ]; then
  while IFS= read -r f; do inputs+=("$f"); done < <(find "$models" \( -name '*.glb' -o -name '*.gltf' \) | sort)
fi

# Median wall time in ms of a command run $runs times; the command's exit code must be 0.
median_ms() {
  local times=() t0 t1
  for ((i = 0; i < runs; i++)); do
    t0=$(date +%s%N)
    "$@" > /dev/null 2>&1 || return 1
    t1=$(date +%s%N)
    times+=($(( (t1 - t0) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {m=a[int((NR+1)/2)]; printf "%.1f", m/1000}'
}

# Bytes of a .glb, or of a .gltf plus the external files its URIs name (buffers, images).
input_bytes() {
  python3 - "$1" <<'PY'
import json, os, sys
f = sys.argv[1]
n = os.path.getsize(f)
if f.endswith(".gltf"):
    d = json.load(open(f))
    for item in d.get("buffers", []) + d.get("images", []):
        u = item.get("uri", "")
        p = os.path.join(os.path.dirname(f), u)
        if u and not u.startswith("data:") and os.path.exists(p):
            n += os.path.getsize(p)
print(n)
PY
}

rows=""
for f in "${inputs[@]}"; do
  name=${f#../shared/models/}
  in_size=$(input_bytes "$f")
  echo "bench: $name" >&2
  if t_lod=$(median_ms "$lod" "$f" -o "$tmp/lod.glb" -q --jobs 1); then
    s_lod=$(stat -c %s "$tmp/lod.glb")
    t_lod_j=$(median_ms "$lod" "$f" -o "$tmp/lod.glb" -q)
  else
    code=0; "$lod" "$f" -o "$tmp/lod.glb" -q > /dev/null 2>&1 || code=$?
    t_lod="exit $code"; s_lod="-"; t_lod_j="-"
  fi
  if t_gp=$(median_ms gltfpack -i "$f" -o "$tmp/gp.glb" -si 0.5); then s_gp=$(stat -c %s "$tmp/gp.glb"); else t_gp="failed"; s_gp="-"; fi
  if t_gpq=$(median_ms gltfpack -i "$f" -o "$tmp/gpq.glb" -si 0.5 -noq); then s_gpq=$(stat -c %s "$tmp/gpq.glb"); else t_gpq="failed"; s_gpq="-"; fi
  rows+="| $name | $in_size | $t_lod | $t_lod_j | $s_lod | $t_gp | $s_gp | $t_gpq | $s_gpq |"$'\n'
done

block="<!-- pipeline:begin -->
## End to end: gltf-lod beside gltfpack

- Date: $(date -u '+%Y-%m-%d %H:%M UTC'); machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) hardware threads; load average at start $(cut -d' ' -f1 /proc/loadavg)
- Command: \`bash bench/bench_pipeline.sh $runs\`; times are the median of $runs runs, wall clock, in ms, including reading and writing files.
- gltf-lod: default options (3 levels at ratio 0.5, so the output holds LOD0 plus 3 levels), .glb output; timed with \`--jobs 1\` and with the default (all hardware threads).
- gltfpack $(gltfpack -v 2>&1 | head -1 | sed 's/^gltfpack //'): \`-si 0.5\` makes ONE simplified level and replaces the mesh (no LOD chain); by default it also quantizes attributes, so \`-noq\` is listed too. Sizes in bytes; input size is the .glb, or the .gltf with the buffers and images its URIs name. A .glb output of gltf-lod keeps external image URIs (images are never re-encoded or embedded), while gltfpack embeds them: compare sizes for inputs with external images (CesiumMilkTruck, FlightHelmet, Lantern, Fox) with that in mind.
- \`exit 3\`: input gltf-lod does not support yet (Draco or meshopt compression, issue 4, or a .glb.gz).

| input | input bytes | gltf-lod ms (1 job) | gltf-lod ms (all) | gltf-lod bytes | gltfpack -si 0.5 ms | gltfpack bytes | gltfpack -noq ms | gltfpack -noq bytes |
|---|--:|--:|--:|--:|--:|--:|--:|--:|
$rows<!-- pipeline:end -->"

out=bench/RESULTS.md
if [ -f "$out" ] && grep -q '<!-- pipeline:begin -->' "$out"; then
  python3 - "$out" "$block" <<'PY'
import sys
p, block = sys.argv[1], sys.argv[2]
s = open(p).read()
b, e = s.index('<!-- pipeline:begin -->'), s.index('<!-- pipeline:end -->') + len('<!-- pipeline:end -->')
open(p, 'w').write(s[:b] + block + s[e:])
PY
else
  printf '\n%s\n' "$block" >> "$out"
fi
echo "bench: table written to $out" >&2
