#!/usr/bin/env bash
# Byte-identity check between two gltf-lod binaries (e.g. before and after a refactoring):
#
#   scripts/compare_outputs.sh OLD_BINARY NEW_BINARY [MODELS_DIR]
#
# Runs both binaries on every .glb/.gltf in samples/ and in MODELS_DIR (default ../shared/models
# relative to the repository) with each option set below, and compares the exit codes and every
# output file (the .glb, or the .gltf with its .bin and the images copied beside it) byte for byte.
# Prints one line per difference and a summary; exits 0 when everything is identical, 1 otherwise.
# GLTFLOD_COMPARE_JOBS (default 2) is passed as --jobs; outputs do not depend on it.
# GLTFLOD_COMPARE_MORE=1 adds the other compressed variants: --draco --draco-fallback, --meshopt,
# --quantize.
set -uo pipefail

if [ $# -lt 2 ]; then
  echo "usage: $0 OLD_BINARY NEW_BINARY [MODELS_DIR]" >&2
  exit 1
fi
old_bin=$(realpath "$1")
new_bin=$(realpath "$2")
repo=$(cd "$(dirname "$0")/.." && pwd)
models=${3:-"$repo/../shared/models"}
jobs=${GLTFLOD_COMPARE_JOBS:-2}

option_sets=("" "--draco" "--meshopt --quantize" "--share-vertices")
if [ "${GLTFLOD_COMPARE_MORE:-0}" = 1 ]; then option_sets+=("--draco --draco-fallback" "--meshopt" "--quantize"); fi

inputs=()
while IFS= read -r f; do inputs+=("$f"); done < <(
  { find "$repo/samples" -maxdepth 1 -type f \( -name '*.glb' -o -name '*.gltf' \)
    [ -d "$models" ] && find "$models" -type f \( -name '*.glb' -o -name '*.gltf' -o -name '*.glb.gz' \); } | LC_ALL=C sort)
if [ ! -d "$models" ]; then echo "warning: $models is absent; samples only" >&2; fi

work=$(mktemp -d "${TMPDIR:-/tmp}/gltflod_compare_XXXXXX")
trap 'rm -rf "$work"' EXIT

runs=0 same=0 differ=0 files=0
declare -A codes=()
for input in "${inputs[@]}"; do
  ext=${input##*.}
  [ "$ext" = gz ] && ext=glb  # refused (exit 3); compared for the exit code
  for opts in "${option_sets[@]}"; do
    runs=$((runs + 1))
    for side in old new; do
      dir="$work/$side"
      rm -rf "$dir" && mkdir -p "$dir"
      bin=$old_bin
      [ "$side" = new ] && bin=$new_bin
      # shellcheck disable=SC2086 # the option set is split on purpose
      "$bin" "$input" $opts -q --jobs "$jobs" -o "$dir/out.$ext" > "$work/$side.log" 2>&1
      echo $? > "$work/$side.code"
    done
    label="${input#"$repo/"} [${opts:-plain}]"
    old_code=$(cat "$work/old.code") new_code=$(cat "$work/new.code")
    codes[$new_code]=$(( ${codes[$new_code]:-0} + 1 ))
    if [ "$old_code" != "$new_code" ]; then
      echo "DIFFERENT exit code $old_code -> $new_code: $label"
      sed 's/^/  new: /' "$work/new.log" | head -3
      differ=$((differ + 1))
      continue
    fi
    if diff -r -q "$work/old" "$work/new" > "$work/diff.txt"; then
      same=$((same + 1))
      files=$((files + $(find "$work/new" -type f | wc -l)))
    else
      echo "DIFFERENT output: $label (exit $new_code)"
      sed 's/^/  /' "$work/diff.txt" | head -5
      differ=$((differ + 1))
    fi
  done
done

summary=""
for c in $(printf '%s\n' "${!codes[@]}" | sort -n); do summary+=" exit $c: ${codes[$c]} runs;"; done
echo "compared ${#inputs[@]} inputs x ${#option_sets[@]} option sets = $runs runs: $same identical ($files output files), $differ different"
echo "new binary:$summary"
[ "$differ" -eq 0 ]
