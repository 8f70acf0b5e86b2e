cmake_minimum_required(VERSION 3.16)
project(gltf-lod VERSION 0.1.0 LANGUAGES CXX)

set(GLTFLOD_TOP_LEVEL OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(GLTFLOD_TOP_LEVEL ON)
endif()

option(GLTFLOD_BUILD_TESTS "Build the doctest unit tests" ${GLTFLOD_TOP_LEVEL})
option(GLTFLOD_BUILD_BENCH "Build the benchmarks" ${GLTFLOD_TOP_LEVEL})
option(GLTFLOD_WERROR "Treat warnings as errors" OFF)
# The libFuzzer target fuzz/fuzz_pipeline.cpp (clang only): the glTF layer is built with coverage
# instrumentation (-fsanitize=fuzzer-no-link); combine with ASan/UBSan in CMAKE_CXX_FLAGS.
option(GLTFLOD_FUZZ "Build the libFuzzer target gltflod_fuzz (needs clang)" OFF)
# With sanitizers in CMAKE_CXX_FLAGS: compile the tests' own sources (tests/*.cpp, the tinygltf
# loader) with -fno-sanitize=all, so that the library, the CLI and the fuzz target stay
# instrumented while the test code, which is checks and file handling, compiles in about half the
# time (test_pipeline.cpp 35 -> 18 s under clang ASan). The link keeps the sanitizer runtimes.
option(GLTFLOD_TESTS_UNINSTRUMENTED "Compile the test sources without sanitizer instrumentation" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(meshoptimizer REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)
if(GLTFLOD_BUILD_TESTS OR GLTFLOD_BUILD_BENCH)
  find_package(TinyGLTF REQUIRED)  # the tests' and benchmarks' independent reader only
endif()

# ---- Draco, and why gltflod links a trimmed copy of libdraco.a (the one place this is explained)
# Draco is linked statically: Debian's libdraco.so (the CMake package's draco::draco target)
# exports a whole tinygltf, which would interpose on libtinygltf.so in any program that links both,
# as the tests and benchmarks do (their loader, tests/mesh_load.cpp, reads with tinygltf). libdraco.a
# carries the same tinygltf (+ stb_image) in the members GLTFLOD_DRACO_TINYGLTF_MEMBERS, and ld
# pulls tiny_gltf_utils.cc.o in for any tinygltf or stbi_* reference it sees before libtinygltf.so
# resolves it, whatever the link order; that copy then overrides libtinygltf.so's ("FS callback
# not set"). So gltflod links a copy of libdraco.a without those members: should Draco code ever
# need them, the link fails instead. `ar d` exits 0 on a member that does not exist, so configure
# first checks with nm that exactly these members define tinygltf or stb_image symbols, and stops
# when the archive differs (a libdraco that renamed them). tests/test_draco.cpp checks at run time
# that no libdraco.so is loaded and that tinygltf comes from libtinygltf.
find_library(GLTFLOD_DRACO_STATIC NAMES libdraco.a)
find_path(GLTFLOD_DRACO_INCLUDE draco/compression/expert_encode.h)
if(NOT GLTFLOD_DRACO_STATIC OR NOT GLTFLOD_DRACO_INCLUDE)
  message(FATAL_ERROR "libdraco.a and the Draco headers are required (Debian: libdraco-dev)")
endif()
set(GLTFLOD_DRACO_TINYGLTF_MEMBERS tiny_gltf_utils.cc.o gltf_decoder.cc.o mesh_io.cc.o scene_io.cc.o)
execute_process(COMMAND "${CMAKE_NM}" -C --defined-only -A "${GLTFLOD_DRACO_STATIC}"
  OUTPUT_VARIABLE gltflod_draco_symbols RESULT_VARIABLE gltflod_nm_result ERROR_QUIET)
if(NOT gltflod_nm_result EQUAL 0)
  message(FATAL_ERROR "cannot list the symbols of ${GLTFLOD_DRACO_STATIC} with ${CMAKE_NM}")
endif()
string(REGEX MATCHALL "[^\n:]+\\.o:[0-9a-fA-F]* [A-Za-z] (tinygltf::|stbi_)" gltflod_hits "${gltflod_draco_symbols}")
set(gltflod_found_members "")
foreach(hit IN LISTS gltflod_hits)
  string(REGEX REPLACE ":.*" "" member "${hit}")
  list(APPEND gltflod_found_members "${member}")
endforeach()
list(REMOVE_DUPLICATES gltflod_found_members)
foreach(member IN LISTS GLTFLOD_DRACO_TINYGLTF_MEMBERS)
  if(NOT member IN_LIST gltflod_found_members)
    message(FATAL_ERROR "${GLTFLOD_DRACO_STATIC} has no member ${member} defining tinygltf/stb_image symbols; "
      "the members that do are: ${gltflod_found_members}. Update GLTFLOD_DRACO_TINYGLTF_MEMBERS (see the comment above it).")
  endif()
endforeach()
foreach(member IN LISTS gltflod_found_members)
  if(NOT member IN_LIST GLTFLOD_DRACO_TINYGLTF_MEMBERS)
    message(FATAL_ERROR "${GLTFLOD_DRACO_STATIC}: member ${member} defines tinygltf/stb_image symbols but would be kept; "
      "add it to GLTFLOD_DRACO_TINYGLTF_MEMBERS (see the comment above it).")
  endif()
endforeach()
set(GLTFLOD_DRACO_TRIMMED "${CMAKE_CURRENT_BINARY_DIR}/libdraco_no_tinygltf.a")
add_custom_command(OUTPUT "${GLTFLOD_DRACO_TRIMMED}"
  COMMAND "${CMAKE_COMMAND}" -E copy "${GLTFLOD_DRACO_STATIC}" "${GLTFLOD_DRACO_TRIMMED}"
  COMMAND "${CMAKE_AR}" d "${GLTFLOD_DRACO_TRIMMED}" ${GLTFLOD_DRACO_TINYGLTF_MEMBERS}
  COMMAND "${CMAKE_RANLIB}" "${GLTFLOD_DRACO_TRIMMED}"
  DEPENDS "${GLTFLOD_DRACO_STATIC}"
  COMMENT "libdraco.a without its tinygltf members"
  VERBATIM)
add_custom_target(gltflod_draco_archive DEPENDS "${GLTFLOD_DRACO_TRIMMED}")

if(GLTFLOD_FUZZ)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  check_cxx_source_compiles("#include <cstdint>
#include <cstddef>
extern \"C\" int LLVMFuzzerTestOneInput(const uint8_t*, size_t) { return 0; }" GLTFLOD_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(NOT GLTFLOD_HAVE_LIBFUZZER)
    message(FATAL_ERROR "GLTFLOD_FUZZ needs a compiler with libFuzzer (Debian: clang and libclang-rt-dev; -DCMAKE_CXX_COMPILER=clang++)")
  endif()
endif()

function(gltflod_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow)
  if(GLTFLOD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# The library: the JSON-free core in src/, the glTF tool in src/gltf/ (docs/ARCHITECTURE.md).
set(GLTFLOD_CORE_SOURCES
  src/topology.cpp
  src/simplify.cpp
  src/face_bvh.cpp
  src/metrics.cpp
  src/shape_metrics.cpp
  src/attribute_seams.cpp
)
set(GLTFLOD_GLTF_SOURCES
  src/gltf/document.cpp
  src/gltf/read.cpp
  src/gltf/validate.cpp
  src/gltf/decode.cpp
  src/gltf/lod_chain.cpp
  src/gltf/error_cap.cpp
  src/gltf/mesh_levels.cpp
  src/gltf/lod_nodes.cpp
  src/gltf/emit_files.cpp
  src/gltf/existing_lods.cpp
  src/gltf/pipeline.cpp
  src/gltf/compress.cpp
  src/gltf/quantize.cpp
  src/gltf/draco_compress.cpp
  src/gltf/repack.cpp
  src/gltf/meshopt_compress.cpp
  src/gltf/write.cpp
  src/gltf/depfile.cpp
  src/gltf/run.cpp
  src/gltf/config.cpp
  src/gltf/draco_io.cpp
  src/gltf/meshopt_io.cpp
)
if(NOT GLTFLOD_FUZZ)
  add_library(gltflod STATIC ${GLTFLOD_CORE_SOURCES} ${GLTFLOD_GLTF_SOURCES})
else()
  # Coverage for the fuzzer where input is parsed and followed: the glTF layer. The core's hot
  # loops (src/*.cpp) stay uninstrumented, so the sanitizer test run that shares this build is not
  # slowed down. The glTF layer is an object library of its own, so that it gets a precompiled
  # nlohmann/json built with its -fsanitize=fuzzer-no-link (clang refuses a PCH built without it).
  add_library(gltflod STATIC ${GLTFLOD_CORE_SOURCES})
  add_library(gltflod_gltf_objects OBJECT ${GLTFLOD_GLTF_SOURCES})
  target_compile_options(gltflod_gltf_objects PRIVATE -fsanitize=fuzzer-no-link)
  target_sources(gltflod PRIVATE $<TARGET_OBJECTS:gltflod_gltf_objects>)
endif()
add_library(gltflod::gltflod ALIAS gltflod)
# Consumers see gltflod.h only: it is linked alone into an include folder of the build tree, and
# the internal headers (src/topology.h, src/gltf/*.h) are PRIVATE (the tests add them themselves).
set(GLTFLOD_PUBLIC_INCLUDE "${CMAKE_CURRENT_BINARY_DIR}/include")
file(MAKE_DIRECTORY "${GLTFLOD_PUBLIC_INCLUDE}")
file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/src/gltflod.h" "${GLTFLOD_PUBLIC_INCLUDE}/gltflod.h" SYMBOLIC COPY_ON_ERROR)
include(GNUInstallDirs)
# The library and the CMake package go into the multiarch folder (lib/x86_64-linux-gnu) where the
# platform has one, as Debian's -dev packages do, whatever the prefix (GNUInstallDirs picks it only
# for the prefix /usr, and the .deb is laid out at configure time). An explicit LIBDIR stays.
# The CMake package files stay in lib/cmake/gltf-lod: a project without languages (an asset-only
# project(app NONE)) has no CMAKE_LIBRARY_ARCHITECTURE, so its find_package does not look in the
# multiarch folder.
set(GLTFLOD_INSTALL_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
set(GLTFLOD_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/gltf-lod")
if(CMAKE_LIBRARY_ARCHITECTURE AND CMAKE_INSTALL_LIBDIR MATCHES "^lib(/${CMAKE_LIBRARY_ARCHITECTURE})?$")
  set(GLTFLOD_INSTALL_LIBDIR "lib/${CMAKE_LIBRARY_ARCHITECTURE}")
  set(GLTFLOD_CMAKE_DIR "lib/cmake/gltf-lod")
endif()
target_include_directories(gltflod PUBLIC "$<BUILD_INTERFACE:${GLTFLOD_PUBLIC_INCLUDE}>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>" PRIVATE src src/gltf)
target_compile_features(gltflod PUBLIC cxx_std_17)
target_include_directories(gltflod SYSTEM PRIVATE "${GLTFLOD_DRACO_INCLUDE}")
add_dependencies(gltflod gltflod_draco_archive)
# The installed library links the installed copy of the trimmed archive (see Install, below).
target_link_libraries(gltflod PRIVATE "$<BUILD_INTERFACE:${GLTFLOD_DRACO_TRIMMED}>"
  "$<INSTALL_INTERFACE:$<INSTALL_PREFIX>/${GLTFLOD_INSTALL_LIBDIR}/gltf-lod/libdraco_no_tinygltf.a>"
  meshoptimizer::meshoptimizer "$<BUILD_INTERFACE:nlohmann_json::nlohmann_json>" Threads::Threads)
gltflod_warnings(gltflod)
if(GLTFLOD_FUZZ)
  # What gltflod's own sources get, but the link.
  target_include_directories(gltflod_gltf_objects PRIVATE "${GLTFLOD_PUBLIC_INCLUDE}" src src/gltf)
  target_include_directories(gltflod_gltf_objects SYSTEM PRIVATE "${GLTFLOD_DRACO_INCLUDE}")
  target_compile_features(gltflod_gltf_objects PRIVATE cxx_std_17)
  target_link_libraries(gltflod_gltf_objects PRIVATE meshoptimizer::meshoptimizer nlohmann_json::nlohmann_json Threads::Threads)
  gltflod_warnings(gltflod_gltf_objects)
endif()
# Precompiled headers: nlohmann/json (and doctest in the tests) are most of what a glTF-layer or
# test source takes to compile, and a cold build (scripts/setup, CI) compiles each of them once
# instead of once per source. In the fuzz build the glTF layer has its own (it takes its own
# options) and the JSON-free core none.
option(GLTFLOD_PCH "Precompile nlohmann/json and doctest for the library and the tests" ON)
if(GLTFLOD_PCH AND NOT GLTFLOD_FUZZ)
  target_precompile_headers(gltflod PRIVATE <nlohmann/json.hpp> <string> <vector> <map> <functional> <algorithm>)
elseif(GLTFLOD_PCH)
  target_precompile_headers(gltflod_gltf_objects PRIVATE <nlohmann/json.hpp> <string> <vector> <map> <functional> <algorithm>)
endif()

add_executable(gltf-lod cli/main.cpp)
target_link_libraries(gltf-lod PRIVATE gltflod::gltflod)
gltflod_warnings(gltf-lod)
# The names an installed package gives (gltf-lod::gltf-lod, gltf-lod::gltflod) work in the build
# tree too, so add_subdirectory and FetchContent consumers use the same spelling.
add_executable(gltf-lod::gltf-lod ALIAS gltf-lod)
add_library(gltf-lod::gltflod ALIAS gltflod)

# ---- Install, the CMake package, CPack (docs/INTEGRATION.md) --------------------------------
# Components: tools (bin/gltf-lod, the package files, gltf_lod_add_lods, the man page) and dev
# (gltflod.h, the static library, the trimmed Draco archive it links, its exported target), the
# .debs gltf-lod and gltf-lod-dev. Two export sets, so that a tools-only install still gives a
# working package.
include(CMakePackageConfigHelpers)
install(TARGETS gltf-lod EXPORT gltf-lodToolTargets RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT tools)
install(TARGETS gltflod EXPORT gltf-lodLibraryTargets ARCHIVE DESTINATION "${GLTFLOD_INSTALL_LIBDIR}" COMPONENT dev)
install(FILES src/gltflod.h DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT dev)
install(FILES "${GLTFLOD_DRACO_TRIMMED}" DESTINATION "${GLTFLOD_INSTALL_LIBDIR}/gltf-lod" COMPONENT dev)
install(EXPORT gltf-lodToolTargets NAMESPACE gltf-lod:: DESTINATION "${GLTFLOD_CMAKE_DIR}" COMPONENT tools)
install(EXPORT gltf-lodLibraryTargets NAMESPACE gltf-lod:: DESTINATION "${GLTFLOD_CMAKE_DIR}" COMPONENT dev)
configure_package_config_file(cmake/gltf-lodConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/gltf-lodConfig.cmake"
  INSTALL_DESTINATION "${GLTFLOD_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/gltf-lodConfigVersion.cmake" COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/gltf-lodConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/gltf-lodConfigVersion.cmake"
  cmake/gltf-lodFunctions.cmake DESTINATION "${GLTFLOD_CMAKE_DIR}" COMPONENT tools)
# The licence and the third-party notice (Draco is Apache-2.0 and linked in), where Debian keeps
# them: share/doc/gltf-lod/copyright.
install(FILES LICENSE packaging/copyright DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/doc/gltf-lod" COMPONENT tools)
# Debian gives every package its own copyright file.
install(FILES LICENSE packaging/copyright DESTINATION "${CMAKE_INSTALL_DATAROOTDIR}/doc/gltf-lod-dev" COMPONENT dev)
# The man page, written from --help (tests/test_cli.cpp checks it names every option --help does).
install(FILES docs/gltf-lod.1 DESTINATION "${CMAKE_INSTALL_MANDIR}/man1" COMPONENT tools)
# In the build tree (add_subdirectory, FetchContent): the same function.
include(cmake/gltf-lodFunctions.cmake)

set(CPACK_PACKAGE_NAME gltf-lod)
set(CPACK_PACKAGE_VENDOR "gltf-lod")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "glTF level-of-detail generator (SESIMP), with depfiles and a CMake package")
set(CPACK_PACKAGE_CONTACT "gltf-lod authors <gltf-lod-maintainers@users.noreply.github.com>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_RESOURCE_FILE_LICENSE "${CMAKE_CURRENT_SOURCE_DIR}/LICENSE")
set(CPACK_GENERATOR DEB)
set(CPACK_COMPONENTS_ALL tools dev)
# Two packages: gltf-lod_<version>_<arch>.deb (the tool) and gltf-lod-dev_<version>_<arch>.deb (the
# library), each with the component's files only.
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME gltf-lod)
set(CPACK_DEBIAN_DEV_PACKAGE_NAME gltf-lod-dev)
set(CPACK_COMPONENT_TOOLS_DESCRIPTION "glTF level-of-detail generator (SESIMP): the gltf-lod tool, its CMake package and gltf_lod_add_lods()")
set(CPACK_COMPONENT_DEV_DESCRIPTION "glTF level-of-detail generator (SESIMP): the gltflod static library and header")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SHLIBDEPS ON)  # Depends from the binary's shared libraries (dpkg-shlibdeps)
# The library's exported target sits beside the tool's package files and needs meshoptimizer's.
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "gltf-lod (= ${PROJECT_VERSION}), libmeshoptimizer-dev")
set(CPACK_DEBIAN_TOOLS_PACKAGE_SUGGESTS "gltf-lod-dev, cmake")
include(CPack)

if(GLTFLOD_FUZZ)
  add_executable(gltflod_fuzz fuzz/fuzz_pipeline.cpp)
  target_compile_options(gltflod_fuzz PRIVATE -fsanitize=fuzzer-no-link)
  target_link_libraries(gltflod_fuzz PRIVATE gltflod::gltflod nlohmann_json::nlohmann_json)
  target_link_options(gltflod_fuzz PRIVATE -fsanitize=fuzzer)
  gltflod_warnings(gltflod_fuzz)
endif()

# The tests' and benchmarks' plain triangle-mesh loader (tinygltf), not part of the library.
if(GLTFLOD_BUILD_TESTS OR GLTFLOD_BUILD_BENCH)
  add_library(gltflod_mesh_load STATIC tests/mesh_load.cpp)
  target_include_directories(gltflod_mesh_load PUBLIC tests)
  target_link_libraries(gltflod_mesh_load PUBLIC gltflod::gltflod PRIVATE TinyGLTF::TinyGLTF)
  gltflod_warnings(gltflod_mesh_load)
  if(GLTFLOD_TESTS_UNINSTRUMENTED)
    target_compile_options(gltflod_mesh_load PRIVATE -fno-sanitize=all)
  endif()
endif()

# Where the real-model corpus lives; tests and benchmarks skip what is absent.
set(GLTFLOD_SHARED_MODELS "${CMAKE_CURRENT_SOURCE_DIR}/../shared/models" CACHE PATH "shared model corpus")

if(GLTFLOD_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  add_executable(gltflod_tests
    tests/main.cpp
    tests/test_simplify.cpp
    tests/test_parallel.cpp
    tests/test_lazy_guard.cpp
    tests/test_properties.cpp
    tests/test_metrics.cpp
    tests/test_shape_metrics.cpp
    tests/test_failure_classes.cpp
    tests/test_cli.cpp
    tests/e2e.cpp
    tests/gltf_oracle.cpp
    tests/test_pipeline.cpp
    tests/test_existing_lods.cpp
    tests/test_compress.cpp
    tests/test_draco.cpp
    tests/test_meshopt_io.cpp
    tests/test_lod_chain.cpp
    tests/test_quantize.cpp
    tests/test_document.cpp
    tests/test_bad_input.cpp
    tests/test_bad_input_data.cpp
    tests/test_fuzz_replay.cpp
    tests/test_depfile.cpp
    tests/test_batch.cpp
    tests/test_config.cpp
    tests/test_layout.cpp
    tests/test_memory.cpp
    tests/test_memory_io.cpp
    tests/test_report.cpp
    tests/test_images.cpp
    tests/test_outputs.cpp
    tests/test_rules.cpp
    tests/test_accessor_bounds.cpp
    tests/test_precedence.cpp
    tests/test_quality_record.cpp
  )
  target_link_libraries(gltflod_tests PRIVATE gltflod::gltflod gltflod_mesh_load doctest::doctest meshoptimizer::meshoptimizer
    ${CMAKE_DL_LIBS})
  # White-box tests of the glTF layer and of the codecs use the internal headers.
  target_include_directories(gltflod_tests PRIVATE src src/gltf fuzz)
  target_compile_definitions(gltflod_tests PRIVATE
    GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}"
    GLTFLOD_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tests"
    GLTFLOD_CLI_PATH="$<TARGET_FILE:gltf-lod>")
  gltflod_warnings(gltflod_tests)
  # The tests' own code is checks and file handling: -O1 compiles it in about half the time of
  # -O3, and the time they run is the library's (built with the build type's flags). Also in the
  # sanitizer build (RelWithDebInfo).
  target_compile_options(gltflod_tests PRIVATE $<$<OR:$<CONFIG:Release>,$<CONFIG:RelWithDebInfo>>:-O1>)
  if(GLTFLOD_TESTS_UNINSTRUMENTED)
    target_compile_options(gltflod_tests PRIVATE -fno-sanitize=all)
  endif()
  if(GLTFLOD_PCH)
    target_precompile_headers(gltflod_tests PRIVATE <doctest/doctest.h> <nlohmann/json.hpp> <filesystem> <string> <vector>
      <map> <set> <functional> <algorithm>)
    # main.cpp defines DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN before it includes doctest.
    set_source_files_properties(tests/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  endif()
  # Two entries: the unit and sample tests (seconds), and the doctest suite "corpus": the cases
  # that need ../shared/models or an external tool (node modules, gltfpack) for their checks
  # (minutes). The core's two corpus cases (test_metrics.cpp, test_properties.cpp) are picked by
  # name, with the case that fails under GLTFLOD_REQUIRE_CORPUS when the corpus is absent.
  set(GLTFLOD_CORE_CORPUS_CASES "metrics: calibration against Metro on the bunny,properties: real meshes from the shared corpus")
  # The fast entry runs in 10 pieces, two at a time (scripts/test_pieces): its cases are serial
  # within a process, and one process left the second core idle (2:41 alone on the 2-core VM).
  add_test(NAME gltflod_tests COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_pieces" 2 10 "$<TARGET_FILE:gltflod_tests>"
    -tse=corpus "-tce=${GLTFLOD_CORE_CORPUS_CASES}")
  # The compressed variants of every corpus model are the longest case: their own entry, so that
  # `ctest -j` runs it beside the others.
  # So is the pipeline over every corpus model, with its --emit variants and second runs.
  set(GLTFLOD_COMPRESSION_CORPUS_CASE "compression: every model in ../shared/models*")
  set(GLTFLOD_PIPELINE_CORPUS_CASE "pipeline: every model in ../shared/models")
  add_test(NAME gltflod_corpus COMMAND gltflod_tests -ts=corpus "-tce=${GLTFLOD_COMPRESSION_CORPUS_CASE},${GLTFLOD_PIPELINE_CORPUS_CASE}")
  add_test(NAME gltflod_corpus_compression COMMAND gltflod_tests -ts=corpus "-tc=${GLTFLOD_COMPRESSION_CORPUS_CASE}")
  add_test(NAME gltflod_corpus_pipeline COMMAND gltflod_tests -ts=corpus "-tc=${GLTFLOD_PIPELINE_CORPUS_CASE}")
  add_test(NAME gltflod_corpus_core COMMAND gltflod_tests "-tc=${GLTFLOD_CORE_CORPUS_CASES},corpus: ../shared/models is present")
  set_tests_properties(gltflod_corpus gltflod_corpus_compression gltflod_corpus_pipeline gltflod_corpus_core PROPERTIES TIMEOUT 7200)
  # ctest -j starts the costliest first (CPU seconds, 2-core VM): on a fresh clone it has no
  # timings of its own, and the longest entry started last would set CI's wall time.
  set_tests_properties(gltflod_corpus PROPERTIES COST 170)
  set_tests_properties(gltflod_corpus_compression PROPERTIES COST 150)
  set_tests_properties(gltflod_corpus_pipeline PROPERTIES COST 160)
  set_tests_properties(gltflod_tests PROPERTIES COST 140)
  # The installed CMake package, consumed by examples/cmake with Ninja and Unix Makefiles.
  option(GLTFLOD_PACKAGE_TESTS "Test the installed CMake package (tests/cmake_package.sh)" ON)
  if(GLTFLOD_PACKAGE_TESTS)
    add_test(NAME gltflod_cmake_package COMMAND bash tests/cmake_package.sh "${CMAKE_BINARY_DIR}"
      WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
endif()

if(GLTFLOD_BUILD_BENCH)
  add_executable(gltflod_bench bench/bench_simplify.cpp bench/procedural.cpp)
  target_link_libraries(gltflod_bench PRIVATE gltflod::gltflod gltflod_mesh_load meshoptimizer::meshoptimizer)
  target_compile_definitions(gltflod_bench PRIVATE GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}")
  gltflod_warnings(gltflod_bench)
  # Issue 8: gltf-lod --levels 4 against meshopt_simplify on game assets (bench/bench_lods.cpp).
  add_executable(gltflod_bench_lods bench/bench_lods.cpp)
  target_link_libraries(gltflod_bench_lods PRIVATE gltflod::gltflod meshoptimizer::meshoptimizer TinyGLTF::TinyGLTF)
  target_compile_definitions(gltflod_bench_lods PRIVATE GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}"
    GLTFLOD_SAMPLES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/samples")
  gltflod_warnings(gltflod_bench_lods)
  # Issue 12: helper of bench/bench_speed.sh (big meshes, meshopt_simplify in process, quality
  # of the outputs read back with tinygltf, wall time and peak RSS of a command).
  add_executable(gltflod_bench_speed bench/bench_speed_tool.cpp bench/procedural.cpp)
  target_link_libraries(gltflod_bench_speed PRIVATE gltflod::gltflod gltflod_mesh_load meshoptimizer::meshoptimizer TinyGLTF::TinyGLTF)
  target_compile_definitions(gltflod_bench_speed PRIVATE GLTFLOD_SHARED_MODELS="${GLTFLOD_SHARED_MODELS}")
  gltflod_warnings(gltflod_bench_speed)
  # Issue 18: the measuring half of bench/shape_bench.sh (folds, cracks, Hausdorff against
  # gltfpack 1.3 and meshopt_simplify). A benchmark: not part of ctest.
  add_executable(gltflod_shape_bench bench/shape_metrics_tool.cpp)
  target_link_libraries(gltflod_shape_bench PRIVATE gltflod::gltflod meshoptimizer::meshoptimizer TinyGLTF::TinyGLTF
    nlohmann_json::nlohmann_json)
  gltflod_warnings(gltflod_shape_bench)
endif()

# ---- Sample generator, glTF validator harness, end-to-end pipeline tests ----------------------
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
