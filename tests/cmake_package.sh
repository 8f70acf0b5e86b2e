#!/usr/bin/env bash
# The installed CMake package, end to end (ctest entry gltflod_cmake_package): installs the build
# into a temporary prefix, then builds examples/cmake with Ninja and with Unix Makefiles and
# checks that the licence, the third-party notice and the man page are installed, and, from the build logs and the outputs' timestamps, that
#   - the first build converts both assets and links a program against gltf-lod::gltflod;
#   - a second build runs nothing;
#   - touching the .bin or the texture of the .gltf re-runs exactly that asset;
#   - touching an unrelated file in the asset folder re-runs nothing;
#   - touching the installed tool re-runs both assets;
# and the configure-time fallback without DEPFILE (GLTF_LOD_NO_DEPFILE=ON) with Makefiles.
# Usage: tests/cmake_package.sh BUILD_DIR (run from the repository root).
set -euo pipefail
build="$(cd "$1" && pwd)"
src="$(pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
# The licence and the third-party notice are installed with the tool (Draco is Apache-2.0).
for f in LICENSE copyright; do
  [ -f "$tmp/prefix/share/doc/gltf-lod/$f" ] || { echo "FAIL: share/doc/gltf-lod/$f is not installed" >&2; exit 1; }
done
[ -f "$tmp/prefix/share/man/man1/gltf-lod.1" ] || { echo "FAIL: the man page share/man/man1/gltf-lod.1 is not installed" >&2; exit 1; }
grep -q "MIT" "$tmp/prefix/share/doc/gltf-lod/copyright" && grep -q "Apache License, Version 2.0" "$tmp/prefix/share/doc/gltf-lod/copyright" ||
  { echo "FAIL: share/doc/gltf-lod/copyright names neither the MIT licence nor Draco's Apache-2.0" >&2; exit 1; }
mkdir -p "$tmp/assets"
cp samples/two_materials.bin samples/uv_sphere.glb "$tmp/assets/"
# two_materials.gltf with a texture (never decoded: any bytes do).
sed 's/^{/{"images":[{"uri":"tex%20one.png"}],/' samples/two_materials.gltf > "$tmp/assets/two_materials.gltf"
printf 'png' > "$tmp/assets/tex one.png"

fail() {
  echo "FAIL ($generator): $*" >&2
  exit 1
}
mtime() { stat -c %.9Y "$1"; }
# Builds; sets ran to the assets whose rule ran, sorted, space-separated.
build_example() {
  cmake --build "$dir" > "$tmp/log" 2>&1 || { cat "$tmp/log"; fail "build failed"; }
  ran="$(grep -o 'gltf-lod [a-z_/]*$' "$tmp/log" | sed 's/gltf-lod //' | sort | tr '\n' ' ' || true)"
}
expect_ran() {
  build_example
  [ "$ran" = "$1" ] || { cat "$tmp/log"; fail "after $2: expected '$1' to run, got '$ran'"; }
}
# clean removes everything the rules in $dir wrote under lods/.
expect_clean() {
  cmake --build "$dir" --target clean > "$tmp/log" 2>&1 || { cat "$tmp/log"; fail "clean failed"; }
  left="$(cd "$dir/lods" && find . -type f | sort | tr '\n' ' ')"
  [ -z "$left" ] || fail "clean left $left"
}

for generator in Ninja "Unix Makefiles"; do
  dir="$tmp/build-${generator// /-}"
  cmake -S examples/cmake -B "$dir" -G "$generator" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_ASSETS="$tmp/assets" \
    > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure failed"; }
  expect_ran "two_materials uv_sphere " "the first build"
  [ -f "$dir/lods/two_materials.glb" ] && [ -f "$dir/lods/uv_sphere.glb" ] && [ -f "$dir/lods/uv_sphere.glb.json" ] || fail "outputs missing"
  "$dir/example_version" | grep -q '^gltflod 0\.' || fail "the program linked against gltf-lod::gltflod does not run"
  # No -q: gltf-lod's summary (and so its warnings) reaches the build log.
  grep -q "^wrote .*lods/uv_sphere.glb" "$tmp/log" || { cat "$tmp/log"; fail "gltf-lod's output is not in the build log"; }
  expect_ran "" "a second build"

  for touched in two_materials.bin "tex one.png"; do
    sleep 0.02
    before="$(mtime "$dir/lods/uv_sphere.glb")"
    touch "$tmp/assets/$touched"
    expect_ran "two_materials " "touching $touched"
    [ "$(mtime "$dir/lods/uv_sphere.glb")" = "$before" ] || fail "uv_sphere.glb was rewritten after touching $touched"
    expect_ran "" "a build after touching $touched"
  done
  touch "$tmp/assets/unrelated.txt"
  expect_ran "" "adding an unrelated file"
  sleep 0.02
  touch "$tmp/prefix/bin/gltf-lod"
  expect_ran "two_materials uv_sphere " "touching the installed tool"
  echo "ok: $generator"
done

# The fallback without DEPFILE (CMake < 3.20 with Makefiles), forced: the dependencies come from
# gltf-lod --print-deps=list at configure time, with a warning.
generator="Unix Makefiles, GLTF_LOD_NO_DEPFILE"
dir="$tmp/build-no-depfile"
cmake -S examples/cmake -B "$dir" -G "Unix Makefiles" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_ASSETS="$tmp/assets" \
  -DGLTF_LOD_NO_DEPFILE=ON > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure failed"; }
grep -q "no DEPFILE support here" "$tmp/configure.log" || fail "no warning about the missing DEPFILE support"
expect_ran "two_materials uv_sphere " "the first build"
expect_ran "" "a second build"
touch "$tmp/assets/tex one.png"
expect_ran "two_materials " "touching tex one.png"
echo "ok: $generator"

# An asset-only project (examples/assets: LANGUAGES NONE) over a tree whose files are all called
# scene.*: BASE_DIR keeps the folders, WARNINGS_AS_ERRORS fails an asset with a warning (and removes
# its stale output), clean removes outputs, reports and depfiles, and without BASE_DIR the two
# scene.glb are a configure error naming both.
mkdir -p "$tmp/tree/props" "$tmp/tree/characters" "$tmp/tree/vehicles/truck"
cp samples/uv_sphere.glb "$tmp/tree/props/scene.glb"
cp samples/morph_shape.glb "$tmp/tree/characters/scene.glb"
cp samples/two_materials.gltf "$tmp/tree/vehicles/truck/scene.gltf"
cp samples/two_materials.bin "$tmp/tree/vehicles/truck/"
tree_outputs="characters/scene.glb props/scene.glb vehicles/truck/scene.glb"
for generator in Ninja "Unix Makefiles"; do
  dir="$tmp/assets-${generator// /-}"
  cmake -S examples/assets -B "$dir" -G "$generator" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_TREE="$tmp/tree" \
    > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure of the LANGUAGES NONE project failed"; }
  expect_ran "characters/scene props/scene vehicles/truck/scene " "the first build of the tree"
  for o in $tree_outputs; do
    [ -f "$dir/lods/$o" ] && [ -f "$dir/lods/$o.json" ] || fail "lods/$o or its report is missing"
  done
  expect_ran "" "a second build of the tree"
  # A warning (a missing texture) fails that asset and removes its previous output.
  sed 's/^{/{"images":[{"uri":"missing.png"}],/' samples/two_materials.gltf > "$tmp/tree/vehicles/truck/scene.gltf"
  if cmake --build "$dir" > "$tmp/log" 2>&1; then cat "$tmp/log"; fail "a warning did not fail the build under WARNINGS_AS_ERRORS"; fi
  grep -q "Warning: .*missing.png not found" "$tmp/log" || { cat "$tmp/log"; fail "the warning is not in the build log"; }
  [ ! -e "$dir/lods/vehicles/truck/scene.glb" ] || fail "the failed asset's stale output is left"
  cp samples/two_materials.gltf "$tmp/tree/vehicles/truck/scene.gltf"
  expect_ran "vehicles/truck/scene " "fixing the warning"
  # clean removes what the rules wrote: outputs, reports, depfiles.
  expect_clean
  echo "ok: $generator, LANGUAGES NONE, BASE_DIR, WARNINGS_AS_ERRORS, clean"
done
# FORMAT gltf with a textured asset: the image goes into the .bin (IMAGES embed), so the rule
# writes nothing it does not declare, and clean leaves nothing.
generator="Ninja, FORMAT gltf, a texture"
mkdir -p "$tmp/tree2/textured"
sed 's/^{/{"images":[{"uri":"tex.png"}],/' samples/two_materials.gltf > "$tmp/tree2/textured/scene.gltf"
cp samples/two_materials.bin "$tmp/tree2/textured/"
printf 'png' > "$tmp/tree2/textured/tex.png"
dir="$tmp/assets-gltf"
cmake -S examples/assets -B "$dir" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_TREE="$tmp/tree2" -DEXAMPLE_FORMAT=gltf \
  > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure failed"; }
expect_ran "textured/scene " "the first build"
left="$(cd "$dir/lods" && find . -type f | sort | tr '\n' ' ')"
[ "$left" = "./textured/scene.bin ./textured/scene.gltf ./textured/scene.gltf.d ./textured/scene.gltf.json " ] ||
  fail "lods/ holds $left (an undeclared image copy?)"
grep -q '"bufferView"' "$dir/lods/textured/scene.gltf" && ! grep -q 'tex.png' "$dir/lods/textured/scene.gltf" ||
  fail "the image is not embedded in the .gltf's .bin"
expect_clean
echo "ok: $generator"

generator="duplicate basenames"
if cmake -S examples/assets -B "$tmp/assets-collide" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_TREE="$tmp/tree" \
  -DEXAMPLE_COLLIDE=ON > "$tmp/configure.log" 2>&1; then fail "two scene.glb without BASE_DIR configured"; fi
flat="$(tr -s ' \n' '  ' < "$tmp/configure.log")"  # CMake wraps long messages
grep -q "would both write" <<< "$flat" || { cat "$tmp/configure.log"; fail "no clear error for two inputs with one output"; }
grep -q "characters/scene.glb" <<< "$flat" && grep -q "props/scene.glb" <<< "$flat" ||
  { cat "$tmp/configure.log"; fail "the error does not name both inputs"; }
echo "ok: $generator"

# IMAGES copy, FORMAT gltf: the images gltf-lod copies beside the outputs are listed at configure
# time (gltf-lod --print-outputs) and declared BYPRODUCTS, so the rule writes nothing undeclared,
# a deleted copy is written again (Ninja: a missing byproduct makes its rule run) and clean removes
# the copies. Two inputs copying one Texture.png into one folder are a configure error.
mkdir -p "$tmp/tree3/textured"
sed 's/^{/{"images":[{"uri":"tex.png"}],/' samples/two_materials.gltf > "$tmp/tree3/textured/scene.gltf"
cp samples/two_materials.bin "$tmp/tree3/textured/"
printf 'png' > "$tmp/tree3/textured/tex.png"
for generator in Ninja "Unix Makefiles"; do
  dir="$tmp/assets-copy-${generator// /-}"
  cmake -S examples/assets -B "$dir" -G "$generator" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_TREE="$tmp/tree3" \
    -DEXAMPLE_FORMAT=gltf -DEXAMPLE_IMAGES=copy > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure failed"; }
  expect_ran "textured/scene " "the first build"
  left="$(cd "$dir/lods" && find . -type f | sort | tr '\n' ' ')"
  [ "$left" = "./textured/scene.bin ./textured/scene.gltf ./textured/scene.gltf.d ./textured/scene.gltf.json ./textured/tex.png " ] ||
    fail "lods/ holds $left"
  expect_ran "" "a second build"
  rm "$dir/lods/textured/tex.png"
  if [ "$generator" = Ninja ]; then
    expect_ran "textured/scene " "deleting the copied image"
    [ -f "$dir/lods/textured/tex.png" ] || fail "the deleted copy was not written again"
  else
    # Make does not re-run a rule for a missing byproduct (CMake's Makefiles only touch it).
    build_example
  fi
  expect_clean
  echo "ok: $generator, IMAGES copy"
done
# IMAGES embed with an image it cannot embed (a KTX2 a texture's core source names: copied beside
# the output instead), and OPTIONS --emit files (scene_LOD1.glb, scene_LOD2.glb beside the output):
# both listed by gltf-lod --print-outputs at configure time and declared BYPRODUCTS, so the rule
# writes nothing undeclared, a deleted one is written again (Ninja) and clean removes them.
mkdir -p "$tmp/tree5/textured"
sed 's/^{/{"images":[{"uri":"tex.png"},{"uri":"tex.ktx2"}],"textures":[{"source":0},{"source":1}],/' samples/two_materials.gltf \
  > "$tmp/tree5/textured/scene.gltf"
cp samples/two_materials.bin "$tmp/tree5/textured/"
printf 'png' > "$tmp/tree5/textured/tex.png"
printf '\253KTX 20\273\r\n\032\n' > "$tmp/tree5/textured/tex.ktx2"
for generator in Ninja "Unix Makefiles"; do
  dir="$tmp/assets-emit-${generator// /-}"
  cmake -S examples/assets -B "$dir" -G "$generator" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_TREE="$tmp/tree5" \
    '-DEXAMPLE_OPTIONS=--emit;files' > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure failed"; }
  expect_ran "textured/scene " "the first build"
  left="$(cd "$dir/lods" && find . -type f | sort | tr '\n' ' ')"
  [ "$left" = "./textured/scene.glb ./textured/scene.glb.d ./textured/scene.glb.json ./textured/scene_LOD1.glb ./textured/scene_LOD2.glb ./textured/tex.ktx2 " ] ||
    fail "lods/ holds $left"
  expect_ran "" "a second build"
  for deleted in tex.ktx2 scene_LOD2.glb; do
    rm "$dir/lods/textured/$deleted"
    if [ "$generator" = Ninja ]; then
      expect_ran "textured/scene " "deleting $deleted"
      [ -f "$dir/lods/textured/$deleted" ] || fail "the deleted $deleted was not written again"
    else
      build_example  # Make does not re-run a rule for a missing byproduct
    fi
  done
  expect_clean
  echo "ok: $generator, IMAGES embed with an image it cannot embed, --emit files"
done
generator="IMAGES copy, one image path for two inputs"
mkdir -p "$tmp/tree4/fox" "$tmp/tree4/truck"
for a in fox truck; do
  sed 's/^{/{"images":[{"uri":"Texture.png"}],/' samples/two_materials.gltf > "$tmp/tree4/$a/$a.gltf"
  cp samples/two_materials.bin "$tmp/tree4/$a/"
  printf "png $a" > "$tmp/tree4/$a/Texture.png"
done
if cmake -S examples/assets -B "$tmp/assets-copy-collide" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DEXAMPLE_TREE="$tmp/tree4" \
  -DEXAMPLE_FORMAT=gltf -DEXAMPLE_IMAGES=copy -DEXAMPLE_COLLIDE=ON > "$tmp/configure.log" 2>&1; then
  fail "two Texture.png copied into flat/ configured"
fi
flat="$(tr -s ' \n' '  ' < "$tmp/configure.log")"
grep -q "would both write $tmp/assets-copy-collide/flat/Texture.png (a copied image" <<< "$flat" ||
  { cat "$tmp/configure.log"; fail "no clear error for two copies onto one path"; }
echo "ok: $generator"
