cmake_minimum_required(VERSION 3.19)
project(snaprom VERSION 0.1.0 LANGUAGES C CXX)

# snaprom: data-driven and model-based LPV reduced-order models (see README.md, docs/design.md).
# Layout: one static library per area (libsrc/<area>, solvers/), combined into the exported
# interface target snaprom::snaprom. Tests live in tests/<area>/ and link only their area.

option(SNAPROM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SNAPROM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(SNAPROM_BUILD_TOOLS "Build the snaprom command-line program" ON)
# AUTO: build the Python module (python/) when pybind11 and the Python headers are found.
set(SNAPROM_BUILD_PYTHON AUTO CACHE STRING "Build the Python module: AUTO (when pybind11 is found), ON, OFF")
set_property(CACHE SNAPROM_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
get_property(_py_help CACHE SNAPROM_BUILD_PYTHON PROPERTY HELPSTRING)
if(_py_help MATCHES "not yet provided")  # the earlier placeholder option's cached OFF default
  set(SNAPROM_BUILD_PYTHON AUTO CACHE STRING "Build the Python module: AUTO (when pybind11 is found), ON, OFF" FORCE)
endif()
option(SNAPROM_WERROR "Treat warnings as errors" OFF)
option(SNAPROM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SNAPROM_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang; coverage-instrumented libraries)" OFF)
option(SNAPROM_USE_BLAS "Let Eigen call OpenBLAS/LAPACKE for large products and decompositions" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(SNAPROM_CCACHE ccache)
if(SNAPROM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SNAPROM_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(SnapromDependencies)
include(SnapromTargets)

# ----------------------------------------------------------------------------- library areas
# snaprom_area(<name> DIR <dir> DEPS <areas/targets...>) globs <dir>/*.cc.
snaprom_area(core    DIR libsrc/core    DEPS Eigen3::Eigen OpenMP::OpenMP_CXX ${SNAPROM_BLAS_LIBS})
if(SNAPROM_WITH_MPI)
  # Only core/communicator.cc sees MPI (PRIVATE: no MPI flags on the other areas' objects).
  target_link_libraries(snaprom_core PRIVATE ${SNAPROM_MPI_TARGET})
  set_source_files_properties(libsrc/core/communicator.cc PROPERTIES COMPILE_DEFINITIONS SNAPROM_WITH_MPI)
endif()
snaprom_area(linalg  DIR libsrc/linalg  DEPS snaprom_core Spectra::Spectra ${SNAPROM_BLAS_LIBS})
snaprom_area(io      DIR libsrc/io      DEPS snaprom_core snaprom_linalg nlohmann_json::nlohmann_json
                                             ${SNAPROM_HDF5_TARGET} ${SNAPROM_MATIO_TARGET})
snaprom_area(signals DIR libsrc/signals DEPS snaprom_core)
snaprom_area(report  DIR libsrc/report  DEPS snaprom_core)
snaprom_area(gramian DIR libsrc/gramian DEPS snaprom_linalg)
snaprom_area(lpv     DIR libsrc/lpv     DEPS snaprom_linalg snaprom_io nlohmann_json::nlohmann_json)
snaprom_area(rom     DIR libsrc/rom     DEPS snaprom_gramian snaprom_lpv)
snaprom_area(mor     DIR libsrc/mor     DEPS snaprom_lpv snaprom_linalg)
snaprom_area(mpc     DIR libsrc/mpc     DEPS snaprom_lpv Ceres::ceres)
snaprom_area(solvers DIR solvers        DEPS snaprom_core snaprom_signals snaprom_io Spectra::Spectra
                                             nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
snaprom_area(studies DIR libsrc/studies DEPS snaprom_rom snaprom_lpv snaprom_mor snaprom_io snaprom_report snaprom_mpc
                                             snaprom_solvers snaprom_signals nlohmann_json::nlohmann_json)

add_library(snaprom INTERFACE)
target_link_libraries(snaprom INTERFACE ${SNAPROM_AREAS})
add_library(snaprom::snaprom ALIAS snaprom)

if(SNAPROM_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(SNAPROM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SNAPROM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SNAPROM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SNAPROM_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_subdirectory(fuzz)
endif()
include(SnapromPython)
add_subdirectory(python)

include(SnapromInstall)
