# An asset-only project (no compiler: LANGUAGES NONE) that consumes an installed gltf-lod: every
# .gltf / .glb of an asset tree (often all called scene.gltf, as downloaded assets come) gets its LODs under lods/
# with the tree's folders kept (BASE_DIR), a report, and warnings failing the build
# (WARNINGS_AS_ERRORS). tests/cmake_package.sh builds it with Ninja and Unix Makefiles. By hand:
#   cmake --install build --prefix /tmp/gltf-lod
#   mkdir -p /tmp/tree/props /tmp/tree/characters
#   cp samples/uv_sphere.glb /tmp/tree/props/scene.glb && cp samples/morph_shape.glb /tmp/tree/characters/scene.glb
#   cmake -S examples/assets -B /tmp/assets -DCMAKE_PREFIX_PATH=/tmp/gltf-lod -DEXAMPLE_TREE=/tmp/tree && cmake --build /tmp/assets
cmake_minimum_required(VERSION 3.20)
project(gltf_lod_assets LANGUAGES NONE)

find_package(gltf-lod 0.1 REQUIRED)

set(EXAMPLE_TREE "" CACHE PATH "an asset tree with scene.gltf / scene.glb files in sub-folders")
if(NOT EXAMPLE_TREE)
  message(FATAL_ERROR "set EXAMPLE_TREE to an asset tree (see the top of this file)")
endif()
file(GLOB_RECURSE scenes CONFIGURE_DEPENDS "${EXAMPLE_TREE}/*.gltf" "${EXAMPLE_TREE}/*.glb")
list(SORT scenes)
# gltf: .gltf + .bin outputs, their images embedded in the .bin (IMAGES embed, the default).
set(EXAMPLE_FORMAT glb CACHE STRING "the outputs' format: glb or gltf")
# copy: the images beside the outputs, declared as byproducts (listed by gltf-lod --print-outputs
# at configure time), so that clean removes them and a deleted one is written again.
set(EXAMPLE_IMAGES embed CACHE STRING "the images: embed, copy or keep")
# For example "--emit;files": one file per level beside each output (<name>_LOD1.glb ...), declared
# as byproducts as the copied images are.
set(EXAMPLE_OPTIONS "" CACHE STRING "more gltf-lod options, a CMake list")

gltf_lod_add_lods(asset_lods
  INPUTS ${scenes}
  BASE_DIR "${EXAMPLE_TREE}"
  OUTPUT_DIR lods
  FORMAT ${EXAMPLE_FORMAT}
  IMAGES ${EXAMPLE_IMAGES}
  LEVELS 2
  REPORT
  WARNINGS_AS_ERRORS
  OPTIONS ${EXAMPLE_OPTIONS})

# Without BASE_DIR, two scene.glb would write one lods/scene.glb, and with IMAGES copy two
# Texture.png one flat/Texture.png: a configure error naming both.
option(EXAMPLE_COLLIDE "add the tree's scenes again without BASE_DIR (a configure error)" OFF)
if(EXAMPLE_COLLIDE)
  gltf_lod_add_lods(colliding_lods INPUTS ${scenes} OUTPUT_DIR flat FORMAT ${EXAMPLE_FORMAT} IMAGES ${EXAMPLE_IMAGES})
endif()
