cmake_minimum_required(VERSION 3.16)
project(gltf-lod VERSION 0.1.0 LANGUAGES CXX)

set(GLTFLOD_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(GLTFLOD_TOP_LEVEL ON)
endif()

option(GLTFLOD_BUILD_TESTS "Build the doctest unit tests" ${GLTFLOD_TOP_LEVEL})
option(GLTFLOD_BUILD_BENCH "Build the benchmarks" ${GLTFLOD_TOP_LEVEL})
option(GLTFLOD_WERROR "Treat warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(meshoptimizer REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)

# Draco (issue 4), linked STATICALLY on purpose: Debian's libdraco.so (the CMake package's
# draco::draco target) exports a whole tinygltf, which would interpose on the libtinygltf.so that
# TinyGLTF::TinyGLTF links. libdraco.a carries the same tinygltf (+ stb_image) in four members,
# and ld pulls tiny_gltf_utils.cc.o in for any tinygltf or stbi_* reference it sees before
# libtinygltf.so resolves it (e.g. tinygltf::LoadImageData from src/mesh_load.cpp), whatever the
# link order; that copy then overrides libtinygltf.so's ("FS callback not set"). So we link a copy
# of libdraco.a without those members: should Draco code ever need them, the link fails instead.
# tests/test_draco.cpp checks at run time that libdraco.so is not loaded and tinygltf comes from
# libtinygltf.
find_library(GLTFLOD_DRACO_STATIC NAMES libdraco.a)
find_path(GLTFLOD_DRACO_INCLUDE draco/compression/expert_encode.h)
if(NOT GLTFLOD_DRACO_STATIC OR NOT GLTFLOD_DRACO_INCLUDE)
  message(FATAL_ERROR "libdraco.a and the Draco headers are required (Debian: libdraco-dev)")
endif()
set(GLTFLOD_DRACO_TRIMMED "${CMAKE_CURRENT_BINARY_DIR}/libdraco_no_tinygltf.a")
add_custom_command(OUTPUT "${GLTFLOD_DRACO_TRIMMED}"
  COMMAND "${CMAKE_COMMAND}" -E copy "${GLTFLOD_DRACO_STATIC}" "${GLTFLOD_DRACO_TRIMMED}"
  COMMAND "${CMAKE_AR}" d "${GLTFLOD_DRACO_TRIMMED}" tiny_gltf_utils.cc.o gltf_decoder.cc.o mesh_io.cc.o scene_io.cc.o
  COMMAND "${CMAKE_RANLIB}" "${GLTFLOD_DRACO_TRIMMED}"
  DEPENDS "${GLTFLOD_DRACO_STATIC}"
  COMMENT "libdraco.a without its tinygltf members"
  VERBATIM)
add_custom_target(gltflod_draco_archive DEPENDS "${GLTFLOD_DRACO_TRIMMED}")

function(gltflod_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow)
  if(GLTFLOD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

add_library(gltflod STATIC
  src/topology.cpp
  src/simplify.cpp
  src/metrics.cpp
  src/mesh_load.cpp
  src/gltf_read.cpp
  src/lod_chain.cpp
  src/pipeline.cpp
  src/gltf_write.cpp
  src/gltf_append.cpp
  src/compress.cpp
  src/attribute_seams.cpp
  src/draco_io.cpp
  src/meshopt_io.cpp
)
target_include_directories(gltflod PUBLIC src)
target_compile_features(gltflod PUBLIC cxx_std_17)
target_include_directories(gltflod SYSTEM PRIVATE "${GLTFLOD_DRACO_INCLUDE}")
target_link_libraries(gltflod PRIVATE "${GLTFLOD_DRACO_TRIMMED}")
add_dependencies(gltflod gltflod_draco_archive)
target_link_libraries(gltflod PUBLIC TinyGLTF::TinyGLTF Threads::Threads)
target_link_libraries(gltflod PRIVATE meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json)
gltflod_warnings(gltflod)

add_executable(gltf-lod cli/main.cpp)
target_link_libraries(gltf-lod PRIVATE gltflod)
gltflod_warnings(gltf-lod)

# Where the real-model corpus lives; tests and benchmarks skip what is absent.
set(GLTFLOD_SHARED_MODELS "${CMAKE_CURRENT_SOURCE_DIR}/../shared/models" CACHE PATH "shared model corpus")

if(GLTFLOD_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_executable(gltflod_tests
    tests/main.cpp
    tests/test_simplify.cpp
    tests/test_properties.cpp
    tests/test_metrics.cpp
    tests/test_cli.cpp
    tests/test_pipeline.cpp
    tests/test_draco.cpp
    tests/test_meshopt_io.cpp
  )
  target_link_libraries(gltflod_tests PRIVATE gltflod doctest::doctest meshoptimizer::meshoptimizer ${CMAKE_DL_LIBS})
  target_compile_definitions(gltflod_tests PRIVATE
    GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}"
    GLTFLOD_CLI_PATH="$<TARGET_FILE:gltf-lod>")
  gltflod_warnings(gltflod_tests)
  add_test(NAME gltflod_tests COMMAND gltflod_tests)
endif()

if(GLTFLOD_BUILD_BENCH)
  add_executable(gltflod_bench bench/bench_simplify.cpp bench/procedural.cpp)
  target_link_libraries(gltflod_bench PRIVATE gltflod meshoptimizer::meshoptimizer)
  target_compile_definitions(gltflod_bench PRIVATE GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}")
  gltflod_warnings(gltflod_bench)
  # Issue 8: gltf-lod --levels 4 against meshopt_simplify on game assets (bench/bench_lods.cpp).
  add_executable(gltflod_bench_lods bench/bench_lods.cpp)
  target_link_libraries(gltflod_bench_lods PRIVATE gltflod meshoptimizer::meshoptimizer TinyGLTF::TinyGLTF)
  target_compile_definitions(gltflod_bench_lods PRIVATE GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}"
    GLTFLOD_SAMPLES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/samples")
  gltflod_warnings(gltflod_bench_lods)
  # Issue 12: helper of bench/bench_speed.sh (big meshes, meshopt_simplify in process, quality
  # of the outputs read back with tinygltf, wall time and peak RSS of a command).
  add_executable(gltflod_bench_speed bench/bench_speed_tool.cpp bench/procedural.cpp)
  target_link_libraries(gltflod_bench_speed PRIVATE gltflod meshoptimizer::meshoptimizer TinyGLTF::TinyGLTF)
  target_compile_definitions(gltflod_bench_speed PRIVATE GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}")
  gltflod_warnings(gltflod_bench_speed)
endif()

# ---- issue 3: sample generator, glTF validator harness, end-to-end pipeline tests -------------
# make_samples writes samples/*.glb|gltf (committed); `cmake --build build --target samples`
# regenerates them in place. tests/test_pipeline.cpp runs gltf-lod on them and on ../shared/models
# and checks every output with tests/validate.mjs (Node.js + npm gltf-validator, found through
# $GLTF_VALIDATOR_DIR, the build directory or tests/node_modules; see the top of validate.mjs).
add_executable(make_samples samples/make_samples.cpp)
target_link_libraries(make_samples PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(make_samples PRIVATE cxx_std_17)
gltflod_warnings(make_samples)
add_custom_target(samples
  COMMAND make_samples "${CMAKE_CURRENT_SOURCE_DIR}/samples"
  COMMENT "Regenerating samples/"
  VERBATIM)
if(GLTFLOD_BUILD_TESTS)
  target_link_libraries(gltflod_tests PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(gltflod_tests make_samples)
  target_compile_definitions(gltflod_tests PRIVATE
    GLTFLOD_SAMPLES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/samples"
    GLTFLOD_VALIDATOR="${CMAKE_CURRENT_SOURCE_DIR}/tests/validate.mjs"
    GLTFLOD_DRACO_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/tests/draco_check.mjs"
    GLTFLOD_MESHOPT_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/tests/meshopt_check.mjs"
    GLTFLOD_VALIDATOR_MODULES="${CMAKE_CURRENT_SOURCE_DIR}/build/validator"
    GLTFLOD_MAKE_SAMPLES_PATH="$<TARGET_FILE:make_samples>")
endif()
