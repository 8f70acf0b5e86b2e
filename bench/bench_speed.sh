#!/usr/bin/env bash
# Issue 12 speed benchmark: gltf-lod --levels 4 on big meshes beside gltfpack -si 0.1 -noq and
# meshopt_simplify to 6.25 % in process, in the same run, commands alternated round by round.
#
#   bash bench/bench_speed.sh [--quick] [--huge] [--rounds N] [--spf X] [--cache DIR] [--out FILE]
#
#   --quick      1 round, bunny_1M only, 0.25 samples per face, no waiting for a quieter machine
#                (smoke test)
#   --huge       also bumpy_sphere_5M and bumpy_sphere_20M (issue 10's memory figures; long)
#   --rounds N   timed rounds (default 5); each round runs every command once, and the order
#                rotates from round to round so that no command always runs first
#   --spf X      compareSurfaces samples per face (default 0.5; Metro's 10 is too slow at 1M+)
#   --cache DIR  where the generated inputs are kept and reused (default build/bench_meshes;
#                delete a file there to regenerate it)
#   --out FILE   write the Markdown section between <!-- speed:begin --> and <!-- speed:end -->
#                into FILE (replacing that block, else appending); default: stdout
#   Without --quick, when the 1-minute load average is above 1.5 at the start, it waits a minute
#   once, then runs anyway; both readings go into the header.
#
# Needs build/gltf-lod and build/gltflod_bench_speed (cmake --build build --target gltf-lod
# gltflod_bench_speed) and gltfpack on PATH (scripts/setup installs it). Progress goes to stderr.
# Every command runs under `gltflod_bench_speed exec`, which records its wall time, user+system
# CPU time and peak RSS (wait4 ru_maxrss). Quality: gltflod::compareSurfaces against the input,
# symmetric Hausdorff and RMS in % of the bounding-box diagonal; gltf-lod's levels are read through
# the MSFT_lod chain and gltfpack's output through its scene, both with tinygltf.
set -euo pipefail
cd "$(dirname "$0")/.."
command_line="bash bench/bench_speed.sh${*:+ $*}"

rounds=5 quick=0 huge=0 spf="" cache=build/bench_meshes out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --huge) huge=1 ;;
    --rounds) rounds=${2:?--rounds needs a value}; shift ;;
    --spf) spf=${2:?--spf needs a value}; shift ;;
    --cache) cache=${2:?--cache needs a value}; shift ;;
    --out) out=${2:?--out needs a value}; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_speed: unknown option $1 (see --help)" >&2; exit 1 ;;
  esac
  shift
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "bench_speed: --rounds wants a positive integer" >&2; exit 1; }
if [ "$quick" = 1 ]; then rounds=1; spf=${spf:-0.25}; fi
spf=${spf:-0.5}

lod=build/gltf-lod
tool=build/gltflod_bench_speed
for b in "$lod" "$tool"; do
  [ -x "$b" ] || { echo "bench_speed: $b not built (cmake --build build --target gltf-lod gltflod_bench_speed)" >&2; exit 1; }
done
command -v gltfpack > /dev/null || { echo "bench_speed: gltfpack not found (apt-get install gltfpack)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
log() { echo "[bench_speed $(date +%H:%M:%S)] $*" >&2; }
t_begin=$(date +%s)

# ---- machine and load -----------------------------------------------------------------------
load1() { cut -d' ' -f1 /proc/loadavg; }
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
load_note="$load_start"
if [ "$quick" = 0 ] && awk -v l="$(load1)" 'BEGIN { exit !(l > 1.5) }'; then
  log "load average $(load1) > 1.5: waiting a minute, then starting at whatever it is then"
  sleep 60
  load_note="$load_start, then after waiting a minute $(cut -d' ' -f1-3 /proc/loadavg)"
fi
cores=$(getconf _NPROCESSORS_ONLN)  # what std::thread::hardware_concurrency reports: --jobs 0

# ---- inputs -----------------------------------------------------------------------------------
meshes=(bunny_1M)
[ "$quick" = 1 ] || meshes+=(bumpy_sphere_2M)
[ "$huge" = 1 ] && meshes+=(bumpy_sphere_5M bumpy_sphere_20M)
mkdir -p "$cache"
: > "$tmp/inputs.txt"
for m in "${meshes[@]}"; do
  if [ -s "$cache/$m.glb" ] && [ -s "$cache/$m.txt" ]; then
    log "$m: reusing $cache/$m.glb"
    echo "$(cat "$cache/$m.txt") (reused from $cache)" >> "$tmp/inputs.txt"
  else
    log "$m: generating $cache/$m.glb"
    "$tool" gen "$m" "$cache/$m.glb" > "$cache/$m.txt.tmp"
    mv "$cache/$m.txt.tmp" "$cache/$m.txt"
    cat "$cache/$m.txt" >> "$tmp/inputs.txt"
  fi
done

# ---- commands ---------------------------------------------------------------------------------
# Configurations timed in every round. When --jobs 0 (the default) means 2, "--jobs 2" is the
# same run, so it is timed once, as the default; --jobs 4 is timed only with more than 2 cores
# and otherwise run once, untimed, for the byte-identity check.
configs=(lod_def lod_j1)
[ "$cores" != 2 ] && configs+=(lod_j2)
[ "$cores" -gt 2 ] && configs+=(lod_j4)
configs+=(gltfpack meshopt)

# run_cfg MESH CFG ROUND: one timed run; appends "mesh cfg round wall_ms rss_kib exit cpu_ms extra"
# to runs.txt (extra: the report JSON for gltf-lod, the in-process ms for meshopt).
run_cfg() {
  local m=$1 cfg=$2 r=$3 in="$cache/$1.glb" res="$tmp/res" extra="-" logf="$tmp/$1.$2.log"
  local cmd
  case "$cfg" in
    lod_def) cmd=("$lod" "$in" -o "$tmp/$m.$cfg.glb" --levels 4 --report "$tmp/$m.$cfg.$r.json" -q) ;;
    lod_j*) cmd=("$lod" "$in" -o "$tmp/$m.$cfg.glb" --levels 4 --jobs "${cfg#lod_j}" --report "$tmp/$m.$cfg.$r.json" -q) ;;
    gltfpack) cmd=(gltfpack -i "$in" -o "$tmp/$m.gltfpack.glb" -si 0.1 -noq) ;;
    meshopt) cmd=("$tool" meshopt "$in" 0.0625 1) ;;
  esac
  if ! "$tool" exec "$res" -- "${cmd[@]}" > "$logf" 2>&1; then
    log "$m $cfg failed: ${cmd[*]}"; cat "$logf" >&2; exit 1
  fi
  case "$cfg" in
    lod_*) extra="$tmp/$m.$cfg.$r.json" ;;
    meshopt) extra=$(awk '$1 == "ms" { print $2 }' "$logf") ;;
  esac
  echo "$m $cfg $r $(cat "$res") $extra" >> "$tmp/runs.txt"
  log "$m $cfg round $r: $(cut -d' ' -f1 "$res") ms wall"
}

: > "$tmp/runs.txt" ; : > "$tmp/quality.txt" ; : > "$tmp/identity.txt"
for m in "${meshes[@]}"; do
  n=${#configs[@]}
  for ((r = 1; r <= rounds; r++)); do
    for ((k = 0; k < n; k++)); do run_cfg "$m" "${configs[(k + r - 1) % n]}" "$r"; done
  done

  # Byte-identity of the outputs for --jobs 1, 2, 4 (and the default).
  for j in 2 4; do
    f="$tmp/$m.lod_j$j.glb"
    if [ ! -f "$f" ]; then
      if [ "$j" = "$cores" ]; then cp "$tmp/$m.lod_def.glb" "$f"
      else
        log "$m: --jobs $j once, untimed, for the byte-identity check"
        "$lod" "$cache/$m.glb" -o "$f" --levels 4 --jobs "$j" -q
      fi
    fi
  done
  same="" differ=""
  for j in def j2 j4; do
    if cmp -s "$tmp/$m.lod_j1.glb" "$tmp/$m.lod_$j.glb"; then same+=" $j"; else differ+=" $j"; fi
  done
  echo "$m $(stat -c %s "$tmp/$m.lod_j1.glb") same:${same// /,} differ:${differ// /,}" >> "$tmp/identity.txt"

  # Quality, once (the outputs are deterministic).
  log "$m: quality of gltf-lod's levels, gltfpack's output and meshopt's ($spf samples per face)"
  "$tool" quality "$cache/$m.glb" "$tmp/$m.lod_j1.glb" lods "$spf" | sed "s/^/$m lod /" >> "$tmp/quality.txt"
  "$tool" quality "$cache/$m.glb" "$tmp/$m.gltfpack.glb" scene "$spf" | sed "s/^/$m gltfpack /" >> "$tmp/quality.txt"
  "$tool" meshopt "$cache/$m.glb" 0.0625 1 "$spf" | grep '^quality' | sed "s/^/$m meshopt /" >> "$tmp/quality.txt"
done
load_end=$(cut -d' ' -f1-3 /proc/loadavg)
t_total=$(( $(date +%s) - t_begin ))

# ---- report -----------------------------------------------------------------------------------
export BS_DATE="$(date -u '+%Y-%m-%d %H:%M UTC')"
export BS_CPU="$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
export BS_CORES="$cores" BS_RAM_KB="$(awk '/MemTotal/ { print $2 }' /proc/meminfo)"
export BS_OS="$(uname -srm)" BS_LOAD_START="$load_note" BS_LOAD_END="$load_end"
export BS_ABOUT="$("$tool" about)" BS_GLTFPACK="$(gltfpack -v 2>&1 | head -1)"
export BS_LODVER="$("$lod" --version 2>&1 | head -1)"
export BS_GIT="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
export BS_DIRTY="$(git status --porcelain -- src cli CMakeLists.txt 2>/dev/null | awk '{ print $2 }' | tr '\n' ' ')"
export BS_BUILT="$(date -u -r "$lod" '+%Y-%m-%d %H:%M UTC')"
export BS_COMMAND="$command_line" BS_ROUNDS="$rounds" BS_SPF="$spf" BS_TOTAL_S="$t_total" BS_QUICK="$quick"
export BS_CONFIGS="${configs[*]}" BS_TMP="$tmp"
python3 - > "$tmp/block.md" <<'PY'
import json, os, statistics as st
E = os.environ
tmp = E["BS_TMP"]
cores = int(E["BS_CORES"])
rounds = int(E["BS_ROUNDS"])

def rows(name):
    return [l.split() for l in open(os.path.join(tmp, name)) if l.strip()]

inputs = {}  # mesh -> (vertices, triangles, description)
for line in open(os.path.join(tmp, "inputs.txt")):
    name, rest = line.split(":", 1)
    parts = rest.split(",", 2)
    inputs[name] = (int(parts[0].split()[0]), int(parts[1].split()[0]), line.strip())
meshes = list(inputs)

runs = {}  # (mesh, cfg) -> list of dicts
for m, cfg, r, wall, rss, code, cpu, extra in rows("runs.txt"):
    d = {"wall": float(wall), "rss_kib": int(rss), "cpu": float(cpu)}
    if cfg.startswith("lod_"):
        j = json.load(open(extra))
        d["time_ms"] = j["totals"]["time_ms"]
        d["chain"] = sum(x["simplify_ms"] for x in j["meshes"])
        d["build"] = sum(l["build_ms"] for x in j["meshes"] for l in x["levels"])
        d["compress"] = j.get("compression", {}).get("time_ms", 0)
        d["stages"] = j.get("stages") or j.get("totals", {}).get("stages") or {}
    elif cfg == "meshopt":
        d["inproc"] = float(extra)
    runs.setdefault((m, cfg), []).append(d)

quality = {}  # (mesh, output) -> list of (name, tris, hausdorff%, rms%)
for m, out, _, name, tris, h, rms in rows("quality.txt"):
    quality.setdefault((m, out), []).append((name, int(tris), float(h), float(rms)))
identity = {r[0]: r[1:] for r in rows("identity.txt")}

def med(m, cfg, key):
    v = [d[key] for d in runs.get((m, cfg), []) if key in d]
    return st.median(v) if v else None

def fms(x):
    return "–" if x is None else f"{x:.0f}" if x >= 100 else f"{x:.1f}"

def label(cfg):
    if cfg == "lod_def":
        return f"gltf-lod --levels 4 (default --jobs = {cores})"
    if cfg.startswith("lod_j"):
        return f"gltf-lod --levels 4 --jobs {cfg[5:]}"
    return {"gltfpack": "gltfpack -si 0.1 -noq", "meshopt": "meshopt_simplify to 6.25 % (in process)"}[cfg]

def wall(m, cfg):
    return med(m, cfg, "inproc") if cfg == "meshopt" else med(m, cfg, "wall")

configs = E["BS_CONFIGS"].split()
ram_gib = int(E["BS_RAM_KB"]) / 1024 / 1024
about = dict(l.split(" ", 1) for l in E["BS_ABOUT"].splitlines())
o = []
o.append("<!-- speed:begin -->")
o.append("## Speed on big meshes (issue 12): gltf-lod beside gltfpack and meshopt_simplify")
o.append("")
o.append(f"- Date: {E['BS_DATE']}; whole run {int(E['BS_TOTAL_S']) // 60} min {int(E['BS_TOTAL_S']) % 60} s")
o.append(f"- CPU: {E['BS_CPU']}, {cores} hardware threads; RAM {ram_gib:.1f} GiB; {E['BS_OS']}")
o.append(f"- Load average (1, 5, 15 min) at start: {E['BS_LOAD_START']}; at end: {E['BS_LOAD_END']}"
         + (" (the machine was shared with other jobs: absolute times are inflated, and the ratios, from alternated runs in one run, are what to compare)"
            if max(float(E['BS_LOAD_START'].split()[0]), float(E['BS_LOAD_END'].split()[0])) > 1.5 else ""))
o.append(f"- Compiler: {about['compiler']} (Release); meshoptimizer {about['meshoptimizer']}; {E['BS_GLTFPACK']} (Debian)")
dirty = E["BS_DIRTY"].strip()
o.append(f"- {E['BS_LODVER']}, built {E['BS_BUILT']} from commit {E['BS_GIT']}"
         + (f" with uncommitted changes in {dirty}" if dirty else " (src/, cli/ clean)"))
o.append(f"- Command: `{E['BS_COMMAND']}`")
o.append(f"- Method: {rounds} round{'s' if rounds > 1 else ''}; each round runs every command once, in an order that rotates "
         "from round to round; times are medians over the rounds, wall clock of the whole process (reading and writing "
         "included), taken by `gltflod_bench_speed exec` (fork, exec, wait4), which also gives the CPU time (user + "
         "system) and the peak RSS (ru_maxrss). meshopt_simplify (`target_error = FLT_MAX`, options 0, on the welded "
         "input) is timed in process around the one call; its RSS is that of the helper process, loading included. "
         "MiB = 2^20 bytes; bytes per vertex = peak RSS / input vertices.")
if cores == 2:
    o.append("- On this machine the default `--jobs` is 2, so `--jobs 2` is the same run and is timed once, as the default; "
             "`--jobs 4` is run once, untimed, for the byte-identity check.")
o.append(f"- Quality: `gltflod::compareSurfaces` of each output against the input, {E['BS_SPF']} sample(s) per face of the "
         "larger mesh per direction (Metro's default is 10: too slow at these sizes), symmetric Hausdorff and RMS in % "
         "of the input's bounding-box diagonal; gltf-lod's levels read with tinygltf through the MSFT_lod chain, gltfpack's "
         "output through its scene (node transforms applied).")
o.append("")
o.append("Inputs (`bench/bench_speed_tool.cpp gen`, written as plain .glb: float POSITION, uint32 indices, one mesh, one node):")
o.append("")
for m in meshes:
    o.append(f"- {inputs[m][2]}")
o.append("")

o.append("### Wall time, memory and quality")
o.append("")
o.append("Quality columns: gltf-lod's last level (LOD4, 6.25 %), gltfpack's one level (10 %), meshopt's one level (6.25 %); "
         "the quality of every gltf-lod level is in the last table but one. *× gltfpack*: this row's median time / gltfpack's. "
         "*jobs 1 / this*: thread scaling (gltf-lod --jobs 1 median time / this row's). *range*: fastest and slowest round.")
o.append("")
o.append("| mesh | command | wall ms (median) | range ms | CPU ms (median) | × gltfpack | jobs 1 / this | peak RSS MiB | peak RSS bytes / input vertex | output triangles | Hausdorff %BBD | RMS %BBD |")
o.append("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|")
for m in meshes:
    verts = inputs[m][0]
    gp = wall(m, "gltfpack")
    j1 = wall(m, "lod_j1")
    for cfg in configs:
        t = wall(m, cfg)
        rss = max(d["rss_kib"] for d in runs[(m, cfg)]) * 1024
        q = quality.get((m, "lod" if cfg.startswith("lod_") else cfg), [])
        q = q[-1] if q else None
        ratio = f"{t / gp:.2f}" if cfg != "gltfpack" and gp else "–"
        scale = f"{j1 / t:.2f}" if cfg.startswith("lod_") and j1 else "–"
        cpu = med(m, cfg, "cpu")
        cpu_s = fms(cpu) + (" (process)" if cfg == "meshopt" else "")
        wall_s = fms(t) + (f" (process {fms(med(m, cfg, 'wall'))})" if cfg == "meshopt" else "")
        key = "inproc" if cfg == "meshopt" else "wall"
        span = [d[key] for d in runs[(m, cfg)]]
        o.append(f"| {m} | {label(cfg)} | {wall_s} | {fms(min(span))}–{fms(max(span))} | {cpu_s} | {ratio} | {scale} | {rss / 2**20:.0f} | {rss / verts:.0f} | "
                 + (f"{q[1]} | {q[2]:.4f} | {q[3]:.4f} |" if q else "– | – | – |"))
o.append("")

o.append("### gltf-lod's own report: the chain against the whole")
o.append("")
o.append("From `--report` (medians over the rounds): *time_ms* is the whole `process()` call, *chain* is `meshes[].simplify_ms` "
         "(the greedy run that makes every level, measuring the levels' errors and the error-cap retries included), *level "
         "build* the sum of `levels[].build_ms` (splitting, vertex cache and fetch optimization, attribute copies), *rest* "
         "what is left (reading, JSON, writing); *process overhead* = wall − time_ms (start-up, exit).")
stage_keys = sorted({k for v in runs.values() for d in v for k in d.get("stages", {})})
if not stage_keys:
    o.append("The report has no finer per-stage split yet.")
o.append("")
hdr = "| mesh | command | wall ms | time_ms | chain ms | level build ms | rest ms | outside the chain, % of time_ms | process overhead ms |"
sep = "|---|---|--:|--:|--:|--:|--:|--:|--:|"
for k in stage_keys:
    hdr += f" {k} |"
    sep += "--:|"
o.append(hdr)
o.append(sep)
for m in meshes:
    for cfg in configs:
        if not cfg.startswith("lod_"):
            continue
        tm, ch, bu, wl = (med(m, cfg, k) for k in ("time_ms", "chain", "build", "wall"))
        row = (f"| {m} | {label(cfg)} | {fms(wl)} | {fms(tm)} | {fms(ch)} | {fms(bu)} | {fms(tm - ch - bu)} | "
               f"{100 * (1 - ch / tm):.1f} % | {fms(wl - tm)} |")
        for k in stage_keys:
            v = [d["stages"][k] for d in runs[(m, cfg)] if k in d.get("stages", {})]
            row += f" {fms(st.median(v)) if v and all(isinstance(x, (int, float)) for x in v) else '–'} |"
        o.append(row)
o.append("")

o.append("### Quality of every level")
o.append("")
o.append("| mesh | output | triangles | % of input | Hausdorff %BBD | RMS %BBD |")
o.append("|---|---|--:|--:|--:|--:|")
for m in meshes:
    tris = inputs[m][1]
    for out, name in (("lod", "gltf-lod"), ("gltfpack", "gltfpack -si 0.1 -noq"), ("meshopt", "meshopt_simplify")):
        for lvl, t, h, r in quality.get((m, out), []):
            what = f"{name} {lvl}" if out == "lod" else name
            o.append(f"| {m} | {what} | {t} | {100 * t / tris:.2f} | {h:.4f} | {r:.4f} |")
o.append("")

o.append("### Byte-identity of gltf-lod's output across --jobs")
o.append("")
o.append("| mesh | output bytes (--jobs 1) | identical to --jobs 1 | different |")
o.append("|---|--:|---|---|")
names = {"def": "default", "j2": "--jobs 2" + (" (the default run)" if cores == 2 else ""),
         "j4": "--jobs 4" + (" (the default run)" if cores == 4 else "")}
for m in meshes:
    size, same, differ = identity[m]
    s = [names[x] for x in same.split(":")[1].split(",") if x]
    d = [names[x] for x in differ.split(":")[1].split(",") if x]
    o.append(f"| {m} | {size} | {', '.join(s) or 'none'} | {', '.join(d) or 'none'} |")
o.append("")

if "bunny_1M" in meshes:
    m = "bunny_1M"
    gp, j1, df = wall(m, "gltfpack"), wall(m, "lod_j1"), wall(m, "lod_def")
    j2 = wall(m, "lod_j2") if ("lod_j2" in configs) else df
    tm, ch = med(m, "lod_def", "time_ms"), med(m, "lod_def", "chain")
    rss = max(d["rss_kib"] for d in runs[(m, "lod_def")]) * 1024 / inputs[m][0]
    size, same, differ = identity[m]
    ident = not differ.split(":")[1]
    def res(ok):
        return "**PASS**" if ok else "**FAIL**"
    o.append("### Issue 12 targets measured here (bunny_1M)")
    o.append("")
    o.append("| target | measured | limit | result |")
    o.append("|---|---|---|---|")
    o.append(f"| 4-level chain, whole process, default --jobs, against gltfpack -si 0.1 -noq | {fms(df)} ms vs {fms(gp)} ms: {df / gp:.2f}× | ≤ 1.0× | {res(df <= gp)} |")
    o.append(f"| the same with --jobs 1 | {fms(j1)} ms vs {fms(gp)} ms: {j1 / gp:.2f}× | ≤ 2.0× | {res(j1 <= 2 * gp)} |")
    o.append(f"| parallel efficiency on one mesh, 2 threads against 1 | {fms(j1)} / {fms(j2)} ms: {j1 / j2:.2f}× | ≥ 1.7× | {res(j1 / j2 >= 1.7)} |")
    o.append(f"| everything outside the chain, default --jobs | {100 * (1 - ch / tm):.1f} % of time_ms ({fms(tm - ch)} of {fms(tm)} ms) | ≤ 25 % | {res(1 - ch / tm <= 0.25)} |")
    o.append(f"| outputs byte-identical for --jobs 1/2/4 | {'identical' if ident else 'differ: ' + differ.split(':')[1]} | identical | {res(ident)} |")
    o.append(f"| process peak RSS per input vertex (reported; the 120 B/vertex limit is the simplifier's own SimplifyStats::working_bytes, measured by gltflod_bench) | {rss:.0f} bytes | – | – |")
    o.append("")
    o.append("The bunny-to-minimum time and the bunny RMS at the paper's counts are measured by `./build/gltflod_bench` (section at the top of this file).")
    o.append("")
o.append("<!-- speed:end -->")
print("\n".join(o))
PY

if [ -n "$out" ]; then
  python3 - "$out" "$tmp/block.md" <<'PY'
import os, sys
p, block = sys.argv[1], open(sys.argv[2]).read().rstrip("\n")
s = open(p).read() if os.path.exists(p) else ""
b, e = "<!-- speed:begin -->", "<!-- speed:end -->"
if b in s and e in s:
    i, j = s.index(b), s.index(e) + len(e)
    s = s[:i] + block + s[j:]
else:
    s += ("" if not s or s.endswith("\n\n") else "\n" if s.endswith("\n") else "\n\n") + block + "\n"
open(p, "w").write(s)
PY
  log "section written to $out (total $((t_total / 60)) min $((t_total % 60)) s)"
else
  cat "$tmp/block.md"
fi
