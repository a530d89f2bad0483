cmake_minimum_required(VERSION 3.25)
project(wetdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WETDEM_TESTS "Build the test suite" ON)
option(WETDEM_BENCH "Build the benchmarks" ON)
option(WETDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WETDEM_PYTHON "Build the Python module (python/, needs pybind11-dev)" ON)
option(WETDEM_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(hwy REQUIRED)  # Google Highway: the vector kernels (src/wetdem/engine/pair_kernel_simd.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

# Warnings are errors from the first commit. -ffp-contract=off keeps a*b+c un-fused, so the
# floating-point results do not depend on which instructions the compiler picks.
add_library(wetdem_warnings INTERFACE)
target_compile_options(wetdem_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror -ffp-contract=off)
if(WETDEM_SANITIZE)
  target_compile_options(wetdem_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                   -fno-sanitize-recover=undefined)
  target_link_options(wetdem_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(WETDEM_PYTHON)
  # Debian's python3 (the one with python3-numpy and pybind11), unless told otherwise
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    message(STATUS "pybind11 not found (apt install pybind11-dev python3-dev): no Python module")
    set(WETDEM_PYTHON OFF)
  endif()
endif()

add_subdirectory(src)
add_subdirectory(apps/wetdem)

if(WETDEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WETDEM_PYTHON)
  add_subdirectory(python)
endif()
if(WETDEM_BENCH)
  add_subdirectory(bench)
endif()
if(WETDEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
