#!/usr/bin/env bash
# Compression benchmark: gltf-lod --levels 3 with no compression (PLAIN), --draco, --meshopt and
# --meshopt --quantize on every sample and every model in ../shared/models, beside glTF-Transform
# (npm @gltf-transform/cli, pinned below) compressing gltf-lod's PLAIN output with `draco` and
# `meshopt` at the same quantization, in the same run. gltf-lod times are the median over RUNS
# runs of the --report's compression.time_ms (encode) and totals.time_ms (whole run);
# glTF-Transform times are the median wall clock (node start-up and WASM init included).
# Every glTF-Transform output is checked against gltf-lod's (meshes, primitives, triangles,
# MSFT_lod references) with bench/gltf_stats.mjs; glTF-Transform does not know MSFT_lod and drops
# it, so it is run with bench/gltf_transform_msft_lod.mjs as --config, which keeps it.
# Writes its table into bench/RESULTS.md between <!-- compress:begin/end --> markers, keeping the
# rest of the file byte for byte.
# Usage: bash bench/bench_compress.sh [RUNS]   (needs build/gltf-lod, node and npm)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
lod=build/gltf-lod
models=../shared/models
gt_version=4.5.1
npm_dir=build/bench-npm
gt=$npm_dir/node_modules/.bin/gltf-transform
gt_config=$npm_dir/msft_lod_config.mjs
[ -x "$lod" ] || { echo "$lod not built (bash scripts/setup)" >&2; exit 1; }
command -v node > /dev/null || { echo "node not found" >&2; exit 1; }
if [ ! -x "$gt" ] || [ "$("$gt" --version 2>/dev/null)" != "$gt_version" ]; then
  echo "bench: installing @gltf-transform/cli@$gt_version into $npm_dir" >&2
  mkdir -p "$npm_dir"
  npm install --prefix "$npm_dir" --no-audit --no-fund "@gltf-transform/cli@$gt_version" > /dev/null
fi
cp bench/gltf_transform_msft_lod.mjs "$gt_config"   # imports must resolve in $npm_dir
cp clients/gltf-transform-msft-lod.js "$npm_dir/"     # the extension the config registers
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
load_start=$(cut -d' ' -f1-3 /proc/loadavg)

# Same quantization as gltf-lod's --draco defaults.
gt_draco_q=(--quantize-position 14 --quantize-normal 10 --quantize-texcoord 12 --quantize-color 8 --quantize-generic 12)
# glTF-Transform meshopt runs with its defaults: --level high quantizes positions to 14 bits,
# UVs 12, colors 8, weights 8, and caps normals at 8 bits (octahedral filter, whatever
# --quantize-normal says), i.e. the bits of gltf-lod --quantize (positions 14, normals 8, UVs 12).

inputs=(samples/*.glb samples/*.gltf)
models_note=""
if [ -d "$models" ]; then
  while IFS= read -r f; do inputs+=("$f"); done < <(find "$models" \( -name '*.glb' -o -name '*.gltf' \) | sort)
else
  models_note="- $models is absent: only the samples were run."$'\n'
fi

# Median wall time in ms of a command run $runs times; the command's exit code must be 0.
median_ms() {
  local times=() t0 t1
  for ((i = 0; i < runs; i++)); do
    t0=$(date +%s%N)
    "$@" > "$tmp/gt.log" 2>&1 || return 1
    t1=$(date +%s%N)
    times+=($(( (t1 - t0) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {m=a[int((NR+1)/2)]; printf "%.1f", m/1000}'
}

# gltf-lod run $runs times with --report; prints "encode_ms total_ms" (medians), or fails with
# the exit code. Output in $2.
lod_runs() {
  local out=$1; shift
  local code=0
  for ((i = 0; i < runs; i++)); do
    for ((try = 0; try < 12; try++)); do  # 126/127: binary being relinked by a build, wait
      code=0
      "$lod" "$@" --levels 3 -q -o "$out" --report "$out.$i.json" > /dev/null 2> "$out.err" || code=$?
      [ "$code" = 126 ] || [ "$code" = 127 ] || break
      sleep 5
    done
    [ "$code" = 0 ] || { echo "$code"; return 1; }
  done
  python3 - "$out" "$runs" <<'PY'
import json, sys
out, n = sys.argv[1], int(sys.argv[2])
enc, tot = [], []
for i in range(n):
    r = json.load(open(f"{out}.{i}.json"))
    enc.append((r.get("compression") or {}).get("time_ms", 0.0))
    tot.append(r["totals"]["time_ms"])
med = lambda a: sorted(a)[(len(a) - 1) // 2]
print(f"{med(enc):.1f} {med(tot):.1f}")
PY
}

stats() { node bench/gltf_stats.mjs "$1"; }
field() { python3 -c 'import json,sys; d=json.loads(sys.argv[1]); v=d[sys.argv[2]]; print(" ".join(v) if isinstance(v,list) else v)' "$1" "$2"; }
has_ext() { python3 -c 'import json,sys; sys.exit(0 if sys.argv[2] in json.loads(sys.argv[1])["extensions"] else 1)' "$1" "$2"; }
# "mesh/prim/tri/lod-ref" fingerprint of a stats line.
shape() { python3 -c 'import json,sys; d=json.loads(sys.argv[1]); print("%d meshes, %d prims, %d tris, %d MSFT_lod refs" % (d["meshes"], d["primitives"], d["triangles"], d["lod_refs"]))' "$1"; }
ratio() { python3 -c 'import sys; a,b=sys.argv[1],sys.argv[2]; print("%.3f" % (float(a)/float(b)) if a.replace(".","").isdigit() and b.replace(".","").isdigit() and float(b) > 0 else "-")' "$1" "$2"; }

# Does --quantize work? (exit 0 and KHR_mesh_quantization in the output)
quant_state="works"
qcode=0
for ((try = 0; try < 12; try++)); do
  qcode=0
  "$lod" samples/uv_sphere.glb --levels 3 --meshopt --quantize -q -o "$tmp/qprobe.glb" > /dev/null 2>&1 || qcode=$?
  [ "$qcode" = 126 ] || [ "$qcode" = 127 ] || break
  sleep 5
done
if [ "$qcode" != 0 ]; then
  quant_state="exit $qcode"
elif ! has_ext "$(stats "$tmp/qprobe.glb")" KHR_mesh_quantization; then
  quant_state="accepted, not applied (exit 0, no KHR_mesh_quantization in the output)"
fi

rows=""
notes=""
nocfg_lost=0; nocfg_lost_refs=0; nocfg_names=""
meets=""
misses=""
nc=""
k=0
for f in "${inputs[@]}"; do
  name=${f#../shared/models/}
  echo "bench: $name" >&2
  k=$((k + 1))
  d=$tmp/$k
  mkdir -p "$d"
  if ! t_plain=$(lod_runs "$d/plain.glb" "$f"); then
    rows+="| $name | - | gltf-lod exit $t_plain | - | - | - | - | - | - | - | - | - | - | - | - | - | - |"$'\n'
    notes+="- $name: gltf-lod exits $t_plain ($(head -c 200 "$d/plain.glb.err" | tr '\n|' '  '))."$'\n'
    continue
  fi
  st_plain=$(stats "$d/plain.glb")
  tris=$(field "$st_plain" triangles)
  s_plain=$(stat -c %s "$d/plain.glb")
  ref_shape=$(shape "$st_plain")

  # gltf-lod compressed outputs
  if r=$(lod_runs "$d/draco.glb" "$f" --draco); then
    s_ld=$(stat -c %s "$d/draco.glb"); t_ld=${r% *}; tt_ld=${r#* }
    [ "$(shape "$(stats "$d/draco.glb")")" = "$ref_shape" ] || notes+="- $name: gltf-lod --draco output differs from PLAIN: $(shape "$(stats "$d/draco.glb")")."$'\n'
  else s_ld="exit $r"; t_ld="-"; tt_ld="-"; fi
  if r=$(lod_runs "$d/meshopt.glb" "$f" --meshopt); then
    s_lm=$(stat -c %s "$d/meshopt.glb"); t_lm=${r% *}; tt_lm=${r#* }
  else s_lm="exit $r"; t_lm="-"; tt_lm="-"; fi
  if [ "$quant_state" = works ] && r=$(lod_runs "$d/meshoptq.glb" "$f" --meshopt --quantize); then
    s_lmq=$(stat -c %s "$d/meshoptq.glb"); t_lmq=${r% *}
    has_ext "$(stats "$d/meshoptq.glb")" KHR_mesh_quantization || s_lmq="$s_lmq (not quantized)"
  elif [ "$quant_state" = works ]; then s_lmq="exit $r"; t_lmq="-"
  else s_lmq="n/a"; t_lmq="n/a"; fi

  # glTF-Transform on the PLAIN output (images gltf-lod copied beside it are read from there).
  gt_cell() {  # $1 = output, rest = command; sets g_size g_time g_cmp g_img
    local out=$1; shift
    g_size="-"; g_time="failed"; g_cmp=""; g_img=0; g_note=""
    if g_time=$(median_ms "$@"); then
      local st; st=$(stats "$out")
      g_size=$(stat -c %s "$out")
      g_img=$(( $(field "$st" image_bytes) - $(field "$st_plain" image_bytes) ))
      if [ "$(shape "$st")" != "$ref_shape" ]; then
        # Only zero-area triangles missing (a Draco encoder drops them): comparable, said so.
        local zdrop; zdrop=$(python3 -c 'import json,sys; a,b=json.loads(sys.argv[1]),json.loads(sys.argv[2]); d=a["triangles"]-b["triangles"]; same=all(a[k]==b[k] for k in ("meshes","primitives","lod_refs")); print(d if same and d>0 and a["zero_area_triangles"]==d else "")' "$st_plain" "$st")
        if [ -n "$zdrop" ]; then g_note="ok, drops the $zdrop zero-area triangles of PLAIN"
        else g_cmp="NOT COMPARABLE: $(shape "$st") vs gltf-lod $ref_shape"; fi
      fi
    else
      g_time="failed"
      g_cmp="failed: $( (grep -i 'error' "$tmp/gt.log" || true) | tail -1 | sed "s#$d/##g" | head -c 160 | tr '|' ' ')"
    fi
    : > "$tmp/gt.log"
  }
  # size shown with the embedded-image bytes glTF-Transform added (gltf-lod keeps them as files)
  show() { if [ "$2" -gt 0 ] 2>/dev/null; then echo "$1 ($(( $1 - $2 )) w/o images)"; else echo "$1"; fi; }
  cmp_size() { if [ "$2" -gt 0 ] 2>/dev/null; then echo $(( $1 - $2 )); else echo "$1"; fi; }

  gt_cell "$d/gt_draco.glb" "$gt" draco "$d/plain.glb" "$d/gt_draco.glb" --config "$gt_config" "${gt_draco_q[@]}"
  s_gd=$g_size; t_gd=$g_time; c_gd=$g_cmp; i_gd=$g_img; n_gd=$g_note
  gt_cell "$d/gt_meshopt.glb" "$gt" meshopt "$d/plain.glb" "$d/gt_meshopt.glb" --config "$gt_config"
  s_gm=$g_size; t_gm=$g_time; c_gm=$g_cmp; i_gm=$g_img; n_gm=$g_note

  # What glTF-Transform does without the MSFT_lod config (once, draco).
  if "$gt" draco "$d/plain.glb" "$d/gt_nocfg.glb" "${gt_draco_q[@]}" > /dev/null 2>&1; then
    nocfg=$(shape "$(stats "$d/gt_nocfg.glb")")
    if [ "$nocfg" != "$ref_shape" ]; then
      if [ "${nocfg%,*}" = "${ref_shape%,*}" ]; then nocfg_lost=$((nocfg_lost + 1)); nocfg_lost_refs=$((nocfg_lost_refs + $(field "$st_plain" lod_refs))); nocfg_names+="${name##*/}, "
      else notes+="- $name: without \`--config\`, glTF-Transform draco writes $nocfg (gltf-lod: $ref_shape)."$'\n'; fi
    fi
  fi

  r_d="-"; r_m="-"
  if [ -n "$c_gd" ] && [[ $s_ld =~ ^[0-9]+$ ]] && [[ $s_gd =~ ^[0-9]+$ ]]; then
    r_d="$(ratio "$s_ld" "$(cmp_size "$s_gd" "$i_gd")") (not comparable)"; nc+="$name draco ($s_ld vs $(cmp_size "$s_gd" "$i_gd"), $r_d); "
  fi
  if [ -n "$c_gm" ] && [[ $s_lmq =~ ^[0-9]+$ ]] && [[ $s_gm =~ ^[0-9]+$ ]]; then
    r_m="$(ratio "$s_lmq" "$(cmp_size "$s_gm" "$i_gm")") (not comparable)"; nc+="$name meshopt ($s_lmq vs $(cmp_size "$s_gm" "$i_gm"), $r_m); "
  fi
  if [ -z "$c_gd" ] && [[ $s_ld =~ ^[0-9]+$ ]]; then
    gd_cmp=$(cmp_size "$s_gd" "$i_gd"); r_d=$(ratio "$s_ld" "$gd_cmp")
    if [ "$s_ld" -le "$gd_cmp" ]; then meets+="$name draco ($s_ld vs $gd_cmp, $r_d); "; else misses+="$name draco ($s_ld vs $gd_cmp, $r_d); "; fi
  fi
  if [ -z "$c_gm" ] && [[ $s_lmq =~ ^[0-9]+$ ]]; then
    gm_cmp=$(cmp_size "$s_gm" "$i_gm"); r_m=$(ratio "$s_lmq" "$gm_cmp")
    if [ "$s_lmq" -le "$gm_cmp" ]; then meets+="$name meshopt ($s_lmq vs $gm_cmp, $r_m); "; else misses+="$name meshopt ($s_lmq vs $gm_cmp, $r_m); "; fi
  elif [ "$s_lmq" = "n/a" ]; then r_m="n/a"; fi
  check=""
  [ -z "$c_gd" ] || check+="draco: $c_gd; "
  [ -z "$c_gm" ] || check+="meshopt: $c_gm; "
  [ -z "$n_gd" ] || check+="draco: $n_gd; "
  [ -z "$n_gm" ] || check+="meshopt: $n_gm; "
  if [ -z "$check" ]; then check="ok"; else check=${check%; }; notes+="- $name: glTF-Transform $check."$'\n'; fi
  rows+="| $name | $tris | $s_plain | $s_ld | $(show "$s_gd" "$i_gd") | $r_d | $s_lm | $s_lmq | $(show "$s_gm" "$i_gm") | $r_m | $t_ld | $t_lm | $t_lmq | $t_gd | $t_gm | ${tt_ld} / ${tt_lm} | $check |"$'\n'
done

[ "$nocfg_lost" = 0 ] || notes="- Without \`--config\` (checked once per input with \`gltf-transform draco\`), glTF-Transform keeps every mesh, primitive, triangle and node but drops MSFT_lod: $nocfg_lost input(s) lose all their $nocfg_lost_refs MSFT_lod references (${nocfg_names%, }), so LOD1..n become orphan nodes. With the config, the *check* column above says ok unless a row says otherwise."$'\n'"$notes"
[ -n "$meets" ] || meets="none; "
[ -n "$misses" ] || misses="none; "
block="<!-- compress:begin -->
## Compression: gltf-lod beside glTF-Transform

- Date: $(date -u '+%Y-%m-%d %H:%M UTC'); machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) hardware threads; load average (1, 5, 15 min) at start $load_start, at end $(cut -d' ' -f1-3 /proc/loadavg)
- Command: \`bash bench/bench_compress.sh $runs\`; every time is the median of $runs runs, in ms.
- gltf-lod: \`--levels 3\` plus nothing (PLAIN), \`--draco\` (position/normal/texcoord/color/generic bits 14/10/12/8/12, speed 5), \`--meshopt\` (lossless), \`--meshopt --quantize\` (positions 14, normals 8, UVs 12); .glb outputs. *enc ms* is the report's \`compression.time_ms\` (encoding plus repacking); the *total ms* column is \`totals.time_ms\` of the draco / meshopt runs.
- \`--quantize\` state in this run: $quant_state.
- glTF-Transform $("$gt" --version) (npm \`@gltf-transform/cli@$gt_version\`, in $npm_dir), run on gltf-lod's PLAIN output: \`gltf-transform draco PLAIN.glb OUT.glb --config CFG ${gt_draco_q[*]}\`; \`gltf-transform meshopt PLAIN.glb OUT.glb --config CFG\` with its default quantization (KHR_mesh_quantization plus EXT_meshopt_compression, \`--level high\`: positions 14 bits, UVs 12 (only UV sets within [0, 1]; others stay float), colors 8, weights 8, and normals and tangents capped at 8 bits by the octahedral filter although \`--quantize-normal\` says 10), i.e. the bits of gltf-lod \`--quantize\`, which it is compared with; gltf-lod \`--meshopt\` alone (lossless) is listed too. Times are wall clock, so they include node start-up and WASM initialisation (several hundred ms).
- CFG is bench/gltf_transform_msft_lod.mjs: glTF-Transform does not implement MSFT_lod and drops it on read (\"Missing optional extension\"); the config registers a small MSFT_lod extension so that the LOD chains survive. Neither tool prunes nodes or meshes in these commands. *check*: meshes, primitives, triangles (index count / 3) and MSFT_lod references of each glTF-Transform output equal gltf-lod's.
- Sizes are bytes of the .glb. gltf-lod's .glb keeps images as external files (copied beside it); glTF-Transform embeds them, so where it did, its size is also given without those image bytes, and the ratio uses that. Ratios: gltf-lod / glTF-Transform (draco: \`--draco\` vs glTF-Transform draco at the same bits; meshopt: \`--meshopt --quantize\` vs glTF-Transform meshopt). Below 1: gltf-lod smaller.
${models_note}
| input | triangles (all levels) | PLAIN bytes | gltf-lod draco bytes | glTF-T draco bytes | draco ratio | gltf-lod meshopt bytes | gltf-lod meshopt+quantize bytes | glTF-T meshopt bytes | meshopt ratio | gltf-lod draco enc ms | gltf-lod meshopt enc ms | gltf-lod meshopt+q enc ms | glTF-T draco ms (wall) | glTF-T meshopt ms (wall) | gltf-lod total ms (draco / meshopt) | check |
|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|
${rows}
Target: gltf-lod's compressed output no larger than glTF-Transform's at the same quantization.
- Meets it: ${meets%; }.
- Misses it: ${misses%; }.
${nc:+- Not comparable (glTF-Transform output differs in meshes, primitives, triangles or MSFT_lod; not counted above): ${nc%; }.
}- gltf-lod \`--meshopt\` alone is lossless, so it is not held to the target (its column against glTF-Transform's shows the cost of not quantizing).$([ "$quant_state" = works ] || echo " The meshopt ratio is n/a because gltf-lod \`--quantize\` is $quant_state.")
${notes:+
Notes:
$notes}<!-- compress:end -->"

out=bench/RESULTS.md
if [ -f "$out" ] && grep -q '<!-- compress:begin -->' "$out"; then
  python3 - "$out" "$block" <<'PY'
import sys
p, block = sys.argv[1], sys.argv[2]
s = open(p, newline='').read()
b, e = s.index('<!-- compress:begin -->'), s.index('<!-- compress:end -->') + len('<!-- compress:end -->')
open(p, 'w', newline='').write(s[:b] + block + s[e:])
PY
else
  printf '\n%s\n' "$block" >> "$out"
fi
echo "bench: table written to $out" >&2
