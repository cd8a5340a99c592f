# Test conventions (no need to edit this file when adding tests):
#   tests/<area>/<name>_test.cc             -> label "unit"
#   tests/<area>/<name>_integration_test.cc -> label "integration"
#   tests/<area>/<name>_realdata_test.cc    -> label "realdata" (skip when ../shared/data is absent)
#   tests/<area>/<name>_slow_test.cc        -> label "slow"
#   tests/<area>/<name>_mpi_test.cc         -> label "mpi" (runs mpirun; built when SNAPROM_WITH_MPI)
# Each file becomes one executable linked to snaprom_<area> (area = folder name; "tools" and
# "install" link the whole library) plus tests/support. The data folder is passed as
# SNAPROM_DATA_DIR (environment overrides), the snaprom CLI path as SNAPROM_CLI.
find_package(GTest REQUIRED)
include(GoogleTest)

set(SNAPROM_DEFAULT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Third-party reference data")
# Which labels get their test executables built; the sanitizer build (scripts/asan-configure.sh) sets
# "unit;integration" so that it compiles only what it runs.
set(SNAPROM_TEST_LABELS "unit;integration;realdata;slow;mpi" CACHE STRING "Labels whose tests are built")
if(SNAPROM_TEST_LABELS STREQUAL "unit;integration;realdata;slow")
  # A cache written before the mpi label existed holds the old default: the label joins it.
  set(SNAPROM_TEST_LABELS "unit;integration;realdata;slow;mpi" CACHE STRING "Labels whose tests are built" FORCE)
endif()

# $<TARGET_FILE:...> is evaluated even in an untaken $<IF:...> branch, so pick the path here:
# with SNAPROM_BUILD_TOOLS=OFF there is no snaprom_cli target and the CLI tests (tests/tools) are skipped.
if(TARGET snaprom_cli)
  set(_snaprom_cli "$<TARGET_FILE:snaprom_cli>")
else()
  set(_snaprom_cli "")
endif()

add_library(snaprom_test_support STATIC support/test_support.cc)
target_include_directories(snaprom_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(snaprom_test_support PUBLIC snaprom_core GTest::gtest)
snaprom_instrument(snaprom_test_support)
target_compile_definitions(snaprom_test_support PUBLIC
    SNAPROM_DEFAULT_DATA_DIR="${SNAPROM_DEFAULT_DATA_DIR}"
    SNAPROM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SNAPROM_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SNAPROM_CLI="${_snaprom_cli}")

file(GLOB _area_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_dir ${_area_dirs})
  if(NOT IS_DIRECTORY ${_dir})
    continue()
  endif()
  get_filename_component(_area ${_dir} NAME)
  if(_area STREQUAL "support" OR _area STREQUAL "data")
    continue()
  endif()
  if(_area STREQUAL "tools" AND NOT TARGET snaprom_cli)
    continue()  # every test there runs the snaprom program
  endif()
  if(_area STREQUAL "install" AND SNAPROM_SANITIZE)
    # The downstream consumer is built without the sanitizer runtime and cannot link instrumented
    # static libraries; the normal build runs this test.
    continue()
  endif()
  if(TARGET snaprom_${_area})
    set(_lib snaprom_${_area})
  else()
    set(_lib snaprom)
  endif()
  file(GLOB _tests CONFIGURE_DEPENDS ${_dir}/*_test.cc)
  foreach(_src ${_tests})
    get_filename_component(_name ${_src} NAME_WE)
    set(_label unit)
    if(_name MATCHES "_integration_test$")
      set(_label integration)
    elseif(_name MATCHES "_realdata_test$")
      set(_label realdata)
    elseif(_name MATCHES "_slow_test$")
      set(_label slow)
    elseif(_name MATCHES "_mpi_test$")
      set(_label mpi)
      if(NOT SNAPROM_WITH_MPI)
        continue()
      endif()
    endif()
    if(NOT _label IN_LIST SNAPROM_TEST_LABELS)
      continue()
    endif()
    set(_exe test_${_area}_${_name})
    add_executable(${_exe} ${_src})
    target_link_libraries(${_exe} PRIVATE ${_lib} snaprom_test_support GTest::gtest_main GTest::gmock)
    snaprom_warnings(${_exe})
    if(_label STREQUAL "mpi")
      target_compile_definitions(${_exe} PRIVATE SNAPROM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    endif()
    if(TARGET snaprom_cli AND _lib STREQUAL "snaprom")
      add_dependencies(${_exe} snaprom_cli)  # CLI tests run the program
    endif()
    set(_timeout 300)
    if(_label STREQUAL "slow")
      set(_timeout 1800)
    endif()
    if(SNAPROM_SANITIZE)
      math(EXPR _timeout "${_timeout} * 3")  # ASan + UBSan at -O1 run a few times slower
    endif()
    gtest_discover_tests(${_exe} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${_area}."
        PROPERTIES LABELS "${_label};${_area}" TIMEOUT ${_timeout}
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endforeach()

# The include graph against the layering of the areas' DEPS (scripts/check_include_graph.py):
# no include from a lower area to a higher one, no cycles, third-party headers only where the
# area's own DEPS name the package.
find_program(SNAPROM_PYTHON3 NAMES python3)
if(SNAPROM_PYTHON3 AND "unit" IN_LIST SNAPROM_TEST_LABELS)
  add_test(NAME core.IncludeGraph.LayersAndNoCycles
           COMMAND ${SNAPROM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_include_graph.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(core.IncludeGraph.LayersAndNoCycles PROPERTIES LABELS "unit;core" TIMEOUT 60)
endif()
