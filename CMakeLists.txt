cmake_minimum_required(VERSION 3.20)
project(bubbly VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUBBLY_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(BUBBLY_TESTS "Build the tests" ON)
option(BUBBLY_SANITIZE "AddressSanitizer + UndefinedBehaviorSanitizer on every bubbly target (scripts/sanitize.sh)" OFF)

# Warnings are an interface target every bubbly target links (STYLE.md habit 11).
add_library(bubbly_warnings INTERFACE)
target_compile_options(bubbly_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                 $<$<BOOL:${BUBBLY_WERROR}>:-Werror>)

find_package(MPI REQUIRED COMPONENTS CXX)

# LAMMPS: the prefix scripts/setup.sh builds (BUBBLY_CACHE, default ~/.cache/bubbly), unless
# the user names one with -DLAMMPS_ROOT=...
set(_bubbly_cache "$ENV{BUBBLY_CACHE}")
if(NOT _bubbly_cache)
  set(_bubbly_cache "$ENV{HOME}/.cache/bubbly")
endif()
# a new LAMMPS_ROOT (scripts/setup.sh keys the prefix by our patches) replaces what an earlier
# configure found, so that the plugin, the tests and the scripts all use the new LAMMPS
if(LAMMPS_ROOT AND LAMMPS_DIR)
  string(FIND "${LAMMPS_DIR}" "${LAMMPS_ROOT}/" _bubbly_at)
  if(NOT _bubbly_at EQUAL 0)
    unset(LAMMPS_DIR CACHE)
    unset(LAMMPS_SOURCE_HEADERS CACHE)
    unset(LAMMPS_EXECUTABLE CACHE)
  endif()
endif()
find_package(LAMMPS CONFIG REQUIRED HINTS "${LAMMPS_ROOT}" "${_bubbly_cache}/lammps")
get_filename_component(LAMMPS_PREFIX "${LAMMPS_DIR}/../../.." ABSOLUTE)
find_path(LAMMPS_SOURCE_HEADERS fix.h HINTS "${LAMMPS_PREFIX}/include/lammps-src" NO_DEFAULT_PATH REQUIRED)
find_program(LAMMPS_EXECUTABLE lmp HINTS "${LAMMPS_PREFIX}/bin" NO_DEFAULT_PATH REQUIRED)
message(STATUS "LAMMPS: ${LAMMPS_PREFIX} (lmp: ${LAMMPS_EXECUTABLE})")

find_path(TOMLPP_INCLUDE toml++/toml.h REQUIRED)
find_path(CLI11_INCLUDE CLI/CLI.hpp REQUIRED)

add_compile_definitions(BUBBLY_VERSION="${PROJECT_VERSION}")

# Sanitized build (scripts/sanitize.sh, build-sanitize/): every bubbly target, the plugin included,
# is instrumented; any undefined behaviour stops the program. LAMMPS's lmp is not instrumented, so
# the tests start it through a wrapper that preloads the compiler's ASan and UBSan runtimes, which
# the sanitized bubblyplugin.so needs loaded first. OFF leaves the build untouched.
set(BUBBLY_TEST_LAMMPS "${LAMMPS_EXECUTABLE}")
if(BUBBLY_SANITIZE)
  set(_bubbly_sanitizers -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${_bubbly_sanitizers})
  add_link_options(${_bubbly_sanitizers})
  foreach(_bubbly_rt asan ubsan)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${_bubbly_rt}.so
                    OUTPUT_VARIABLE _bubbly_${_bubbly_rt} OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT IS_ABSOLUTE "${_bubbly_${_bubbly_rt}}" OR NOT EXISTS "${_bubbly_${_bubbly_rt}}")
      message(FATAL_ERROR "BUBBLY_SANITIZE: ${CMAKE_CXX_COMPILER} has no lib${_bubbly_rt}.so")
    endif()
  endforeach()
  set(BUBBLY_TEST_LAMMPS "${CMAKE_BINARY_DIR}/lmp-sanitized")
  file(WRITE "${BUBBLY_TEST_LAMMPS}"
       "#!/bin/sh\n# LAMMPS for the sanitized tests (BUBBLY_SANITIZE): lmp with the ASan and UBSan runtimes that the sanitized bubblyplugin.so needs\n"
       "LD_PRELOAD=\"${_bubbly_asan}:${_bubbly_ubsan}\${LD_PRELOAD:+:\$LD_PRELOAD}\" exec \"${LAMMPS_EXECUTABLE}\" \"\$@\"\n")
  file(CHMOD "${BUBBLY_TEST_LAMMPS}" PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
       GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  message(STATUS "Sanitizers: address, undefined (tests start ${BUBBLY_TEST_LAMMPS})")
endif()

add_subdirectory(coupler)
add_subdirectory(flow)
add_subdirectory(particles)

if(BUBBLY_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
