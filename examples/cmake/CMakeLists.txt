# A project that consumes an installed gltf-lod: LODs for two assets at build time, rebuilt when
# an asset, its .bin, a texture or the tool changes (tests/cmake_package.sh builds it with Ninja
# and Unix Makefiles). By hand, from the repository root:
#   cmake --install build --prefix /tmp/gltf-lod
#   cmake -S examples/cmake -B /tmp/example -DCMAKE_PREFIX_PATH=/tmp/gltf-lod && cmake --build /tmp/example
cmake_minimum_required(VERSION 3.20)
project(gltf_lod_example LANGUAGES CXX)

find_package(gltf-lod 0.1 REQUIRED)

# Where the two assets are: the repository's samples by default.
set(EXAMPLE_ASSETS "${CMAKE_CURRENT_SOURCE_DIR}/../../samples" CACHE PATH "folder with two_materials.gltf and uv_sphere.glb")

gltf_lod_add_lods(example_lods
  INPUTS "${EXAMPLE_ASSETS}/two_materials.gltf" "${EXAMPLE_ASSETS}/uv_sphere.glb"
  LEVELS 2
  REPORT
  OUTPUTS_VAR lod_files)

# The library target, for programs that call gltflod::process() themselves.
add_executable(example_version version.cpp)
target_link_libraries(example_version PRIVATE gltf-lod::gltflod)
