#!/usr/bin/env bash
# Size benchmark (issue 21): LOD0 alone, gltf-lod `--levels 0 --meshopt --quantize` beside
# gltfpack `-cc` (Debian's gltfpack, or $GLTFPACK) on every model in ../shared/models and every
# sample, both written as .gltf. Counted: the mesh data (bench/mesh_bytes.py: the bufferViews of
# mesh attributes, indices and morph targets, at their compressed length), split by semantic, so
# that images, animations (gltfpack resamples them) and JSON do not blur the geometry. gltfpack's
# default quantization is gltf-lod's: positions 14 bits, normals and tangents 8, UVs 12, colours 8.
# Its position grid spans the whole scene; gltf-lod's spans each mesh group (finer on scenes of
# meshes of different sizes), which the table shows beside the total.
# Usage: bash bench/bench_size.sh [--out FILE]   (default: the <!-- size:begin/end --> block of
# bench/RESULTS.md; "-" for stdout). Needs build/gltf-lod, gltfpack and python3.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$root/bench/RESULTS.md
[ "${1:-}" = "--out" ] && out=$2
lod=$root/build/gltf-lod
gltfpack=${GLTFPACK:-gltfpack}
models=${GLTFLOD_SHARED_MODELS:-$root/../shared/models}
[ -x "$lod" ] || { echo "$lod not built" >&2; exit 1; }
command -v "$gltfpack" > /dev/null || { echo "gltfpack not found (apt-get install gltfpack, or set GLTFPACK)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bytes=$root/bench/mesh_bytes.py
rows=$tmp/rows.txt
: > "$rows"
i=0
while IFS= read -r f; do
  i=$((i + 1))
  d=$tmp/$i
  mkdir -p "$d/us" "$d/gp"
  in=$f
  case "$f" in *.gz) gunzip -c "$f" > "$d/in.glb"; in=$d/in.glb ;; esac
  shown=${f#"$models"/}
  shown=${shown#"$root"/}
  us=- gp=- note=""
  if "$lod" "$in" --levels 0 --meshopt --quantize -q -o "$d/us/out.gltf" > "$d/us.log" 2>&1; then
    us=$(python3 "$bytes" "$d/us/out.gltf")
  else
    note="gltf-lod failed: $(head -c 200 "$d/us.log" | tr '\n|' '  ')"
  fi
  if "$gltfpack" -i "$in" -o "$d/gp/out.gltf" -cc > "$d/gp.log" 2>&1 && [ -f "$d/gp/out.gltf" ]; then
    gp=$(python3 "$bytes" "$d/gp/out.gltf")
  else
    note="$note gltfpack failed: $(grep -m1 -i 'error\|unsupported' "$d/gp.log" | head -c 160 | tr '|' ' ')"
  fi
  printf '%s\t%s\t%s\t%s\n' "$shown" "$us" "$gp" "$note" >> "$rows"
done < <( (find "$models" \( -name '*.glb' -o -name '*.gltf' -o -name '*.glb.gz' \); find "$root/samples" \( -name '*.glb' -o -name '*.gltf' \)) | sort)

python3 - "$rows" "$out" "$("$gltfpack" -v 2>&1 | head -1)" "$(git -C "$root" rev-parse --short HEAD)" <<'PY'
import json, sys, datetime, os, re
rows, out, gpv, commit = sys.argv[1:5]
lines = []
stamp = datetime.datetime.utcnow().strftime('%Y-%m-%d %H:%M UTC')
lines.append('<!-- size:begin -->')
lines.append('## Size: LOD0 with `--meshopt --quantize` beside gltfpack `-cc`')
lines.append('')
lines.append(f'- Date: {stamp}; commit {commit}; {gpv}; command: `bash bench/bench_size.sh`.')
lines.append('- Mesh bytes (`bench/mesh_bytes.py`): the compressed bufferViews of mesh attributes, indices and '
             'morph targets, each counted once; images, animations, skins and JSON are not counted. '
             'gltf-lod: `--levels 0 --meshopt --quantize`; gltfpack: `-cc` (its defaults otherwise: it may merge '
             'meshes and drop unused data). *ratio* = gltf-lod / gltfpack (below 1: gltf-lod smaller). '
             '*without POSITION*: the same ratio over every other stream, since the two position grids differ '
             '(gltfpack: one for the scene; gltf-lod: one per mesh group, finer where meshes differ in size).')
lines.append('')
lines.append('| input | triangles (ours / gltfpack) | gltf-lod bytes | gltfpack -cc bytes | ratio | POSITION (ours / gltfpack) | TEXCOORD | NORMAL+TANGENT | indices | without POSITION | streams both wrote | note |')
lines.append('|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|')
won = lost = 0
worst = []
for line in open(rows):
    shown, us, gp, note = (line.rstrip('\n').split('\t') + [''])[:4]
    if us == '-' or gp == '-':
        lines.append(f'| {shown} | | | | | | | | | | | {note.strip()} |')
        continue
    u, g = json.loads(us), json.loads(gp)
    ub, gb = u['by'], g['by']
    def pair(*keys):
        a = sum(ub.get(k, 0) for k in keys); b = sum(gb.get(k, 0) for k in keys)
        return f'{a} / {b}' if a or b else ''
    ratio = u['total'] / g['total'] if g['total'] else float('inf')
    rest_u = u['total'] - ub.get('POSITION', 0); rest_g = g['total'] - gb.get('POSITION', 0)
    rest = f'{rest_u / rest_g:.3f}' if rest_g else ''
    # gltfpack drops streams no material reads (UVs of untextured materials, lightmap UVs) and
    # morph normal deltas; gltf-lod keeps everything. Compared on the semantics both wrote:
    both = [k for k in ub if gb.get(k, 0) > 0 and ub[k] > 0]
    bu, bg = sum(ub[k] for k in both), sum(gb[k] for k in both)
    common = f'{bu / bg:.3f}' if bg else ''
    dropped = [k for k in ub if ub[k] > 0 and gb.get(k, 0) == 0]
    if dropped:
        note = (note + ' gltfpack drops ' + ', '.join(dropped)).strip()
    if u['triangles'] != g['triangles']:
        note = (note + f' gltfpack writes {g["triangles"]} triangles of {u["triangles"]}').strip()
    if ratio <= 1: won += 1
    else: lost += 1; worst.append((ratio, shown, common))
    lines.append(f'| {shown} | {u["triangles"]} / {g["triangles"]} | {u["total"]} | {g["total"]} | {ratio:.3f} | '
                 f'{pair("POSITION")} | {pair("TEXCOORD")} | {pair("NORMAL", "TANGENT")} | {pair("indices")} | {rest} | {common} | {note} |')
lines.append('')
worst.sort(reverse=True)
lines.append(f'Target: no larger than gltfpack -cc. Meets it: {won} inputs; misses it: {lost}' +
             (': ' + ', '.join(f'{s} ({r:.3f}; {c} on the streams both wrote)' for r, s, c in worst) if worst else '') + '.')
lines.append('Inputs gltfpack cannot read (Draco-compressed, or refused as invalid) have no gltfpack column.')
lines.append('<!-- size:end -->')
block = '\n'.join(lines) + '\n'
if out == '-':
    sys.stdout.write(block)
else:
    text = open(out).read() if os.path.exists(out) else ''
    if '<!-- size:begin -->' in text:
        text = re.sub(r'<!-- size:begin -->.*?<!-- size:end -->\n?', lambda m: block, text, flags=re.S)
    else:
        text = text.rstrip('\n') + '\n\n' + block
    open(out, 'w').write(text)
PY
