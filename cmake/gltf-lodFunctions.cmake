# gltf_lod_add_lods(<target> INPUTS files... [OUTPUT_DIR dir] [BASE_DIR dir] [FORMAT glb|gltf]
#                   [LEVELS n] [CONFIG file] [COMPRESS none|draco|meshopt] [IMAGES embed|copy|keep]
#                   [REPORT] [QUIET]
#                   [WARNINGS_AS_ERRORS] [OPTIONS args...] [OUTPUTS_VAR var])
#
# One add_custom_command per input: gltf-lod writes OUTPUT_DIR/<name>.<FORMAT> (default
# ${CMAKE_CURRENT_BINARY_DIR}/lods, glb) and a depfile listing everything it read (the input,
# its .bin and textures, the config), so that editing any of them re-runs exactly that asset. The
# tool is in DEPENDS too, so rebuilding gltf-lod re-runs the assets. The outputs are attached to
# <target> (created as a custom target in ALL when it does not exist). REPORT writes
# <output>.json beside each output. OUTPUTS_VAR receives the output paths.
#
# BASE_DIR (relative to CMAKE_CURRENT_SOURCE_DIR): each input's folder relative to it is kept
# under OUTPUT_DIR (BASE_DIR/trees/oak/scene.gltf -> OUTPUT_DIR/trees/oak/scene.glb); every input
# must be inside it. Two inputs that would write one output (two scene.gltf without BASE_DIR, or
# in two calls) are a configure error naming both.
# gltf-lod's warnings reach the build log (its summary too; QUIET passes -q, which keeps only
# errors). WARNINGS_AS_ERRORS passes --warnings-as-errors: a warning fails the asset (exit 5) and
# nothing is written. The report, the depfile and a .gltf's .bin are declared BYPRODUCTS, so the
# generator's clean removes them. IMAGES (default embed, for FORMAT gltf too: the images go into
# the .bin) is passed as --images. Everything else a run writes is listed at configure time by the
# installed tool (gltf-lod --print-outputs) and declared BYPRODUCTS too: the images IMAGES copy
# copies, an image embed cannot embed and copies instead (a KTX2 or WebP a texture's core source
# names), and the level files of OPTIONS --emit files (<name>_LOD1 ... and their .bin, and for a
# .gltf <name>_shared.bin), so that clean removes them and, with Ninja, a deleted one is written
# again. The configure re-runs when
# an input or the config changes, so that a new image or level is declared. In a build tree that
# builds gltf-lod itself the tool does not exist yet at configure time: IMAGES copy and OPTIONS
# --emit files are then a configure error, and under embed an image it cannot embed is copied
# undeclared (as is a level file when the CONFIG's defaults set emit).
#
# DEPFILE needs CMake >= 3.20 with the Makefile generators (>= 3.7 with Ninja). Before that the
# dependencies are read once at configure time with `gltf-lod --print-deps=list` (the configure
# re-runs when an input changes), with a warning. GLTF_LOD_NO_DEPFILE=ON forces that path.
include_guard(GLOBAL)

# _gltf_lod_tool_list(<var> <tool> <target> <input> <flag> [args...]): the lines that
# `<tool> <input> <flag> [args...]` prints at configure time (--print-deps=list, --print-outputs),
# as a CMake list in <var>; a failure stops the configure, naming the target and the input.
function(_gltf_lod_tool_list var tool target input flag)
  execute_process(COMMAND "${tool}" "${input}" ${flag} ${ARGN}
    OUTPUT_VARIABLE lines RESULT_VARIABLE result ERROR_VARIABLE error)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "gltf_lod_add_lods(${target}): gltf-lod ${flag} failed on ${input}: ${error}")
  endif()
  string(REGEX REPLACE "\n$" "" lines "${lines}")
  string(REPLACE ";" "\\;" lines "${lines}")
  string(REPLACE "\n" ";" lines "${lines}")
  set(${var} "${lines}" PARENT_SCOPE)
endfunction()

function(gltf_lod_add_lods target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "REPORT;QUIET;WARNINGS_AS_ERRORS" "OUTPUT_DIR;BASE_DIR;FORMAT;LEVELS;CONFIG;COMPRESS;IMAGES;OUTPUTS_VAR" "INPUTS;OPTIONS")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "gltf_lod_add_lods: unknown arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_INPUTS)
    message(FATAL_ERROR "gltf_lod_add_lods(${target}): INPUTS is empty")
  endif()
  if(NOT TARGET gltf-lod::gltf-lod)
    message(FATAL_ERROR "gltf_lod_add_lods: no gltf-lod::gltf-lod target and no gltf-lod on PATH (set GLTF_LOD_EXECUTABLE)")
  endif()
  if(NOT arg_OUTPUT_DIR)
    set(arg_OUTPUT_DIR "${CMAKE_CURRENT_BINARY_DIR}/lods")
  endif()
  get_filename_component(arg_OUTPUT_DIR "${arg_OUTPUT_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")
  if(arg_BASE_DIR)
    get_filename_component(arg_BASE_DIR "${arg_BASE_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  if(NOT arg_FORMAT)
    set(arg_FORMAT glb)
  endif()
  if(NOT arg_FORMAT MATCHES "^(glb|gltf)$")
    message(FATAL_ERROR "gltf_lod_add_lods(${target}): FORMAT must be glb or gltf, not ${arg_FORMAT}")
  endif()

  if(NOT arg_IMAGES)
    set(arg_IMAGES embed)  # nothing beside the output that no rule declares
  endif()
  if(NOT arg_IMAGES MATCHES "^(embed|copy|keep)$")
    message(FATAL_ERROR "gltf_lod_add_lods(${target}): IMAGES must be embed, copy or keep, not ${arg_IMAGES}")
  endif()
  set(options --images "${arg_IMAGES}")
  if(arg_QUIET)
    list(APPEND options -q)
  endif()
  if(arg_WARNINGS_AS_ERRORS)
    list(APPEND options --warnings-as-errors)
  endif()
  if(DEFINED arg_LEVELS)
    list(APPEND options --levels "${arg_LEVELS}")
  endif()
  set(config_dep "")
  if(arg_CONFIG)
    get_filename_component(config "${arg_CONFIG}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND options --config "${config}")
    set(config_dep "${config}")
  endif()
  if(arg_COMPRESS STREQUAL "draco")
    list(APPEND options --draco)
  elseif(arg_COMPRESS STREQUAL "meshopt")
    list(APPEND options --meshopt)
  elseif(arg_COMPRESS AND NOT arg_COMPRESS STREQUAL "none")
    message(FATAL_ERROR "gltf_lod_add_lods(${target}): COMPRESS must be none, draco or meshopt, not ${arg_COMPRESS}")
  endif()
  list(APPEND options ${arg_OPTIONS})

  # The tool as a file at configure time: an installed (imported) gltf-lod, not one this build makes.
  set(tool "")
  get_target_property(imported gltf-lod::gltf-lod IMPORTED)
  if(imported)
    foreach(property IMPORTED_LOCATION IMPORTED_LOCATION_RELEASE IMPORTED_LOCATION_RELWITHDEBINFO IMPORTED_LOCATION_NOCONFIG)
      get_target_property(location gltf-lod::gltf-lod ${property})
      if(location AND NOT tool)
        set(tool "${location}")
      endif()
    endforeach()
  endif()
  if(arg_IMAGES STREQUAL "copy" AND NOT tool)
    message(FATAL_ERROR "gltf_lod_add_lods(${target}): IMAGES copy needs an installed gltf-lod, which lists the copies at "
      "configure time so that they are declared; this build makes gltf-lod itself. Use IMAGES embed or keep.")
  endif()
  list(FIND arg_OPTIONS "--emit" emit_at)
  if(NOT emit_at EQUAL -1 AND NOT tool)
    math(EXPR emit_at "${emit_at} + 1")
    list(LENGTH arg_OPTIONS n)
    if(emit_at LESS n)
      list(GET arg_OPTIONS ${emit_at} emit)
      if(emit STREQUAL "files")
        message(FATAL_ERROR "gltf_lod_add_lods(${target}): OPTIONS --emit files needs an installed gltf-lod, which lists the "
          "level files at configure time so that they are declared; this build makes gltf-lod itself.")
      endif()
    endif()
  endif()

  set(use_depfile ON)
  if(GLTF_LOD_NO_DEPFILE OR (CMAKE_VERSION VERSION_LESS 3.20 AND NOT CMAKE_GENERATOR MATCHES "Ninja"))
    set(use_depfile OFF)
    message(WARNING "gltf_lod_add_lods(${target}): no DEPFILE support here (CMake ${CMAKE_VERSION}, ${CMAKE_GENERATOR}); "
      "the dependencies are read at configure time (gltf-lod --print-deps=list)")
  endif()

  set(outputs "")
  foreach(input IN LISTS arg_INPUTS)
    get_filename_component(input "${input}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    get_filename_component(name "${input}" NAME_WLE)
    # The output's folder: OUTPUT_DIR, plus the input's folder relative to BASE_DIR.
    set(output_dir "${arg_OUTPUT_DIR}")
    if(arg_BASE_DIR)
      get_filename_component(input_dir "${input}" DIRECTORY)
      file(RELATIVE_PATH rel "${arg_BASE_DIR}" "${input_dir}")
      if(rel MATCHES "^\\.\\./|^\\.\\.$" OR IS_ABSOLUTE "${rel}")
        message(FATAL_ERROR "gltf_lod_add_lods(${target}): the input ${input} is not inside BASE_DIR ${arg_BASE_DIR}")
      endif()
      if(rel)
        set(output_dir "${output_dir}/${rel}")
      endif()
    endif()
    set(output "${output_dir}/${name}.${arg_FORMAT}")
    file(RELATIVE_PATH comment_name "${arg_OUTPUT_DIR}" "${output_dir}/${name}")
    # Two inputs must not write one output, in this call or any other (a raw CMake error about
    # the .rule file otherwise, or one asset silently replacing the other).
    get_property(earlier GLOBAL PROPERTY "GLTF_LOD_OUTPUT_OF:${output}")
    if(earlier)
      message(FATAL_ERROR "gltf_lod_add_lods(${target}): the inputs ${earlier} and ${input} would both write ${output}; "
        "give BASE_DIR to keep their folders under OUTPUT_DIR, or add them with different OUTPUT_DIRs")
    endif()
    set_property(GLOBAL PROPERTY "GLTF_LOD_OUTPUT_OF:${output}" "${input}")
    file(MAKE_DIRECTORY "${output_dir}")
    set(byproducts "${output}.d")
    if(arg_FORMAT STREQUAL "gltf")
      list(APPEND byproducts "${output_dir}/${name}.bin")
    endif()
    if(tool)
      # What the run will write, from the input's JSON: copied images (copy, and what embed
      # cannot embed) and --emit files' level files become byproducts.
      _gltf_lod_tool_list(written "${tool}" "${target}" "${input}" --print-outputs -o "${output}" ${options})
      list(REMOVE_ITEM written "${output}" "${output_dir}/${name}.bin")
      # Two rules must not write one file (Fox's and Truck's Texture.png into one folder).
      foreach(file IN LISTS written)
        get_property(earlier GLOBAL PROPERTY "GLTF_LOD_OUTPUT_OF:${file}")
        if(earlier)
          message(FATAL_ERROR "gltf_lod_add_lods(${target}): the inputs ${earlier} and ${input} would both write ${file} "
            "(a copied image or a level file); give BASE_DIR or different OUTPUT_DIRs, or use IMAGES embed")
        endif()
        set_property(GLOBAL PROPERTY "GLTF_LOD_OUTPUT_OF:${file}" "${input}")
      endforeach()
      list(APPEND byproducts ${written})
      list(REMOVE_DUPLICATES byproducts)
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${input}" ${config_dep})
    endif()
    set(report "")
    if(arg_REPORT)
      set(report --report "${output}.json")
      list(APPEND byproducts "${output}.json")
    endif()
    if(use_depfile)
      if(POLICY CMP0116)
        cmake_policy(PUSH)
        cmake_policy(SET CMP0116 NEW)  # CMake rewrites the depfile's paths for the generator
      endif()
      add_custom_command(OUTPUT "${output}"
        BYPRODUCTS ${byproducts}
        COMMAND gltf-lod::gltf-lod "${input}" -o "${output}" --depfile "${output}.d" ${options} ${report}
        DEPENDS "${input}" gltf-lod::gltf-lod ${config_dep}
        DEPFILE "${output}.d"
        COMMENT "gltf-lod ${comment_name}"
        VERBATIM)
      if(POLICY CMP0116)
        cmake_policy(POP)
      endif()
    else()
      set(deps "${input}")
      if(tool)
        _gltf_lod_tool_list(listed "${tool}" "${target}" "${input}" --print-deps=list ${options})
        set(deps ${listed})
      endif()
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${input}")
      list(REMOVE_ITEM byproducts "${output}.d")
      add_custom_command(OUTPUT "${output}"
        BYPRODUCTS ${byproducts}
        COMMAND gltf-lod::gltf-lod "${input}" -o "${output}" ${options} ${report}
        DEPENDS ${deps} gltf-lod::gltf-lod ${config_dep}
        COMMENT "gltf-lod ${comment_name}"
        VERBATIM)
    endif()
    list(APPEND outputs "${output}")
  endforeach()

  if(TARGET ${target})
    target_sources(${target} PRIVATE ${outputs})
  else()
    add_custom_target(${target} ALL DEPENDS ${outputs})
  endif()
  if(arg_OUTPUTS_VAR)
    set(${arg_OUTPUTS_VAR} "${outputs}" PARENT_SCOPE)
  endif()
endfunction()
