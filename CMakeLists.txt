cmake_minimum_required(VERSION 3.25)
project(lockworm VERSION 0.1.0 DESCRIPTION "C. elegans neural-hardware / physics co-simulation" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The static libraries are linked into the Python module (a shared object)
# as well as into the programs.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(LOCKWORM_WERROR "Treat warnings in project code as errors" OFF)
option(LOCKWORM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LOCKWORM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(LOCKWORM_FUZZ "Build only the parsers and their libFuzzer targets (clang; tests/fuzz)" OFF)
option(LOCKWORM_PYTHON "Build the lockworm Python module (python/; needs pybind11-dev, python3-dev)" ON)
# Debian's interpreter, never another one found first on PATH: Debian's
# python3-numpy, python3-pytest and pybind11-dev are installed for it only.
set(Python3_EXECUTABLE "/usr/bin/python3" CACHE FILEPATH "Python interpreter the lockworm module is built and tested for")
set(LOCKWORM_CONNECTOME_DIR "${PROJECT_SOURCE_DIR}/../shared/data/connectome" CACHE PATH
    "Folder with the published connectome tables (read in place, never copied)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(pugixml REQUIRED)  # NeuroML2 import (scene/neuroml.hpp)
find_package(GTest REQUIRED)
find_package(verilator REQUIRED)
# run.format "hdf5" (run/hdf5.hpp): the C library, Debian's libhdf5-dev,
# through pkg-config (FindHDF5 would need the C language enabled for its
# test compile).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
include(cmake/cholmod.cmake)

# Warnings for project targets only; Eigen and the system headers stay quiet.
add_library(lockworm_warnings INTERFACE)
target_compile_options(lockworm_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${LOCKWORM_WERROR}>:-Werror>)
if(LOCKWORM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The fuzz tree: the parsers and what they reach, instrumented for libFuzzer
# and the sanitizers, and the fuzz targets; nothing else.
if(LOCKWORM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  foreach(stage anatomy hls physics analysis neural stimuli scene)
    add_subdirectory(${stage})
  endforeach()
  add_subdirectory(tests/fuzz)
  return()
endif()

enable_testing()
# One folder per stage of the data flow (docs/architecture.md), in
# dependency order.
add_subdirectory(anatomy)
add_subdirectory(hls)
add_subdirectory(rtl)
add_subdirectory(physics)
add_subdirectory(analysis)
add_subdirectory(neural)
add_subdirectory(engine)
add_subdirectory(stimuli)
add_subdirectory(bridge)
add_subdirectory(scene)
add_subdirectory(run)
add_subdirectory(report)
add_subdirectory(study)
add_subdirectory(sweep)
add_subdirectory(cli)
# The Python module loads into an uninstrumented interpreter, which an
# ASan-built shared object cannot run in: none in the sanitize tree.
if(LOCKWORM_PYTHON AND NOT LOCKWORM_SANITIZE)
  add_subdirectory(python)
endif()
add_subdirectory(tests)
if(LOCKWORM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
