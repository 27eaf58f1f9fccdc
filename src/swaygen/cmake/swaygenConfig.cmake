# swaygen's CMake package: swaygen_add_effects() builds effect sources (.sway) as part of a
# CMake build, rerunning swaygen for exactly the sources whose inputs changed.
#
#   # configure with -Dswaygen_DIR="$(swaygen cmake-dir)"
#   find_package(swaygen CONFIG REQUIRED)
#   swaygen_add_effects(TARGET shaders SOURCES fx/grass.sway fx/cloth.sway
#                       [OUT <dir>]            # default: ${CMAKE_CURRENT_BINARY_DIR}/<TARGET>
#                       [TARGETS wgsl glsl300es ...]  [VARIANT <filter>]
#                       [INCLUDE <dir> ...]    # more folders `import "..."` may read
#                       [NO_VALIDATE] [ALL])
#
# Design (see docs/build-systems.md, "CMake"):
# - One custom command per source, each `swaygen build <source> --depfile ...` into the shared
#   OUT folder, so touching a library file reruns only the sources that import it (their
#   depfiles name it). The steps may run in parallel: swaygen holds a lock on OUT while it
#   builds, and each build of named sources leaves the other sources' output alone.
# - Every step gets `-I` for the folders of all SOURCES (plus INCLUDE): the same import roots
#   for all, so they share the cache in OUT with the step below.
# - Configure once: the outputs are known at configure time from `swaygen build --list`, run
#   once per source, and written to CMakeFiles/<TARGET>.swaygen/<source>.files. Those lists,
#   not the sources, are the configure dependencies: each step rewrites its source's list
#   (`--list-file`) only when the set of files changes (a variant added or removed), so an edit
#   reruns that source's step and nothing else, and only a changed set of files reconfigures
#   (at the next build: the step has written the new files already). A source that does not
#   compile when CMake configures declares no files: its step runs, and fails with swaygen's
#   diagnostic, as every later error in it does (a build error, never a configure error).
# - OUT/swaygen-unity/ (the Unity driver, when a Unity target is built) is written from every
#   effect's manifest: one more step owns it, a build of all SOURCES after the per-source steps
#   (cheap: they are all fresh in the cache). So OUT belongs to one swaygen_add_effects() call.

if(CMAKE_VERSION VERSION_LESS 3.20)
  set(swaygen_FOUND FALSE)
  set(swaygen_NOT_FOUND_MESSAGE "swaygen's CMake module needs CMake 3.20 or newer (DEPFILE)")
  return()
endif()

include_guard(GLOBAL)

# Depfile paths as CMake documents them (absolute, here). Set in this file's own policy scope
# (find_package gives it one), so the caller's stays as it was: swaygen_add_effects() records
# it when defined and uses it when called. A PUSH/POP around its add_custom_command() calls
# would leave the POP unreached when a FATAL_ERROR stops it, and CMake would add a second
# error, "cmake_policy PUSH without matching POP", to the real one.
cmake_policy(SET CMP0116 NEW)

set(SWAYGEN_CMAKE_DIR "${CMAKE_CURRENT_LIST_DIR}")

if(NOT SWAYGEN_EXECUTABLE)
  find_program(_swaygen_program NAMES swaygen)
  if(NOT _swaygen_program)
    set(swaygen_FOUND FALSE)
    set(swaygen_NOT_FOUND_MESSAGE
        "swaygen is not on PATH: install it (pip install swaygen) or set SWAYGEN_EXECUTABLE "
        "(a command line, e.g. \"/usr/bin/python3;-m;swaygen\")")
    return()
  endif()
  set(SWAYGEN_EXECUTABLE "${_swaygen_program}" CACHE STRING
      "The swaygen command line (a list: e.g. python3;-m;swaygen)")
endif()

# Write `content` to `file` unless it holds that already: a configure dependency that is
# written with the same content keeps its modification time.
function(_swaygen_write_if_changed file content)
  if(EXISTS "${file}")
    file(READ "${file}" _old)
    if(_old STREQUAL content)
      return()
    endif()
  endif()
  file(WRITE "${file}" "${content}")
endfunction()

# A path with a `;` cannot be one element of a CMake list (every list operation splits it, and
# so would the command lines made of them): refused by name, not split into two folders.
function(_swaygen_no_semicolon target what path)
  if(path MATCHES ";")
    message(FATAL_ERROR "swaygen_add_effects(${target}): ${what} `${path}` has a `;` in its "
                        "name, which CMake lists split at: rename it")
  endif()
endfunction()

function(swaygen_add_effects)
  cmake_parse_arguments(PARSE_ARGV 0 _sg "ALL;NO_VALIDATE" "TARGET;OUT;VARIANT"
                        "SOURCES;TARGETS;INCLUDE")
  if(_sg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "swaygen_add_effects: unknown arguments: ${_sg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT _sg_TARGET OR NOT _sg_SOURCES)
    message(FATAL_ERROR "swaygen_add_effects: TARGET <name> and SOURCES <files...> are needed")
  endif()
  if(NOT _sg_OUT)
    set(_sg_OUT "${CMAKE_CURRENT_BINARY_DIR}/${_sg_TARGET}")
  endif()
  _swaygen_no_semicolon("${_sg_TARGET}" "OUT" "${_sg_OUT}")
  cmake_path(ABSOLUTE_PATH _sg_OUT BASE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" NORMALIZE)
  string(REGEX REPLACE "/$" "" _sg_OUT "${_sg_OUT}")  # `out/` would spell outputs `out//x`
  get_property(_taken GLOBAL PROPERTY SWAYGEN_OUT_FOLDERS)
  if("${_sg_OUT}" IN_LIST _taken)
    message(FATAL_ERROR "swaygen_add_effects(${_sg_TARGET}): OUT ${_sg_OUT} is already used by "
                        "another swaygen_add_effects(): give each call its own OUT folder")
  endif()
  set_property(GLOBAL APPEND PROPERTY SWAYGEN_OUT_FOLDERS "${_sg_OUT}")
  # --list prints paths with links resolved: compare them with OUT's and the source folder's
  file(MAKE_DIRECTORY "${_sg_OUT}")
  file(REAL_PATH "${_sg_OUT}" _real_out)
  file(REAL_PATH "${CMAKE_CURRENT_SOURCE_DIR}" _real_src)

  set(_sources "")
  set(_roots "")
  foreach(_src IN LISTS _sg_SOURCES)
    _swaygen_no_semicolon("${_sg_TARGET}" "source" "${_src}")
    cmake_path(ABSOLUTE_PATH _src BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" NORMALIZE)
    if(NOT EXISTS "${_src}" OR IS_DIRECTORY "${_src}")
      message(FATAL_ERROR "swaygen_add_effects(${_sg_TARGET}): no such source file: ${_src}")
    endif()
    list(APPEND _sources "${_src}")
    cmake_path(GET _src PARENT_PATH _dir)
    list(APPEND _roots "${_dir}")
  endforeach()
  foreach(_dir IN LISTS _sg_INCLUDE)
    _swaygen_no_semicolon("${_sg_TARGET}" "INCLUDE folder" "${_dir}")
    cmake_path(ABSOLUTE_PATH _dir BASE_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" NORMALIZE)
    list(APPEND _roots "${_dir}")
  endforeach()
  list(REMOVE_DUPLICATES _roots)

  set(_args -o "${_sg_OUT}")
  foreach(_t IN LISTS _sg_TARGETS)
    list(APPEND _args -t "${_t}")
  endforeach()
  if(DEFINED _sg_VARIANT)
    list(APPEND _args --variant "${_sg_VARIANT}")
  endif()
  foreach(_dir IN LISTS _roots)
    list(APPEND _args -I "${_dir}")
  endforeach()
  set(_build_args ${_args})
  if(_sg_NO_VALIDATE)
    list(APPEND _build_args --no-validate)
  endif()

  set(_stamps "${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles/${_sg_TARGET}.swaygen")
  set(_all "")
  set(_manifests "")
  set(_engine "")
  set(_lists "")
  foreach(_src IN LISTS _sources)
    cmake_path(GET _src STEM _stem)
    string(MD5 _hash "${_src}")
    string(SUBSTRING "${_hash}" 0 8 _hash)
    set(_depfile "${_stamps}/${_stem}-${_hash}.d")
    set(_listfile "${_stamps}/${_stem}-${_hash}.files")
    set(_stamp "${_stamps}/${_stem}-${_hash}.stamp")
    file(RELATIVE_PATH _shown "${CMAKE_SOURCE_DIR}" "${_src}")
    execute_process(
      COMMAND ${SWAYGEN_EXECUTABLE} build "${_src}" ${_args} --list
      WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
      RESULT_VARIABLE _rc OUTPUT_VARIABLE _listed ERROR_VARIABLE _errors)
    if(NOT _rc EQUAL 0)
      # Not a configure error: the step fails the build with the diagnostic (and the source's
      # first good build writes its list, which reconfigures).
      message(STATUS "swaygen_add_effects(${_sg_TARGET}): ${_shown} does not build now "
                     "(`swaygen build --list` exit ${_rc}); its build step will say why")
      set(_listed "")
    endif()
    _swaygen_write_if_changed("${_listfile}" "${_listed}")
    list(APPEND _lists "${_listfile}")
    string(REPLACE "\n" ";" _listed "${_listed}")
    set(_outs "")
    foreach(_line IN LISTS _listed)
      if(_line STREQUAL "")
        continue()
      endif()
      cmake_path(ABSOLUTE_PATH _line BASE_DIRECTORY "${_real_src}" NORMALIZE)
      cmake_path(IS_PREFIX _real_out "${_line}" NORMALIZE _inside)
      if(NOT _inside)
        message(FATAL_ERROR "swaygen_add_effects(${_sg_TARGET}): `swaygen build --list` named "
                            "${_line}, outside ${_sg_OUT}")
      endif()
      file(RELATIVE_PATH _rel "${_real_out}" "${_line}")
      if(_rel MATCHES "^swaygen-unity/")
        list(APPEND _engine "${_sg_OUT}/${_rel}")
      else()
        list(APPEND _outs "${_sg_OUT}/${_rel}")
        if(_rel MATCHES "/manifest\\.json$")
          list(APPEND _manifests "${_sg_OUT}/${_rel}")
        endif()
      endif()
    endforeach()
    # The stamp: an output the step always has, also when its files are not known yet.
    add_custom_command(
      OUTPUT ${_outs} "${_stamp}"
      COMMAND ${SWAYGEN_EXECUTABLE} build "${_src}" ${_build_args} --depfile "${_depfile}"
              --list-file "${_listfile}"
      COMMAND "${CMAKE_COMMAND}" -E touch "${_stamp}"
      DEPENDS "${_src}"
      DEPFILE "${_depfile}"
      WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
      COMMENT "swaygen ${_shown}"
      VERBATIM)
    list(APPEND _all ${_outs} "${_stamp}")
  endforeach()
  if(_engine)
    list(REMOVE_DUPLICATES _engine)
    add_custom_command(
      OUTPUT ${_engine}
      COMMAND ${SWAYGEN_EXECUTABLE} build ${_sources} ${_build_args}
              --depfile "${_stamps}/swaygen-unity.d"
      DEPENDS ${_manifests}
      DEPFILE "${_stamps}/swaygen-unity.d"
      WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
      COMMENT "swaygen Unity driver of ${_sg_TARGET}"
      VERBATIM)
    list(APPEND _all ${_engine})
  endif()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_lists})
  if(_sg_ALL)
    add_custom_target(${_sg_TARGET} ALL DEPENDS ${_all})
  else()
    add_custom_target(${_sg_TARGET} DEPENDS ${_all})
  endif()
  list(FILTER _all EXCLUDE REGEX "\\.stamp$")
  set_target_properties(${_sg_TARGET} PROPERTIES SWAYGEN_OUT "${_sg_OUT}"
                                                 SWAYGEN_OUTPUTS "${_all}")
endfunction()
