set(SNAPROM_AREAS "")

function(snaprom_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-unknown-pragmas)
  if(SNAPROM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
      # GCC 12 reports false positives inside Eigen's vectorised copies (GCC bugs 105593/106199):
      # they stay visible as warnings but do not fail the build.
      target_compile_options(${target} PRIVATE -Wno-error=stringop-overread -Wno-error=array-bounds
                                               -Wno-error=stringop-overflow -Wno-error=maybe-uninitialized)
    endif()
  endif()
  snaprom_instrument(${target})
endfunction()

# Sanitizer / fuzzer instrumentation of one target (SNAPROM_SANITIZE, SNAPROM_FUZZ).
function(snaprom_instrument target)
  if(SNAPROM_SANITIZE)
    # Any UBSan report fails the run (no recovery); ASan's leak check is on by default on Linux.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all
                                             -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all)
  endif()
  if(SNAPROM_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

# One static library per area. Headers are included as "core/trajectory.h" (libsrc/ on the include
# path) and installed under include/snaprom/.
function(snaprom_area name)
  cmake_parse_arguments(A "" "DIR" "DEPS" ${ARGN})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${A_DIR}/*.cc)
  set(_target snaprom_${name})
  if(_src)
    add_library(${_target} STATIC ${_src})
    target_link_libraries(${_target} PUBLIC ${A_DEPS})
    snaprom_warnings(${_target})
    set(_scope PUBLIC)
  else()
    add_library(${_target} INTERFACE)
    target_link_libraries(${_target} INTERFACE ${A_DEPS})
    set(_scope INTERFACE)
  endif()
  target_include_directories(${_target} ${_scope}
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/libsrc>
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(SNAPROM_USE_BLAS)
    target_compile_definitions(${_target} ${_scope} EIGEN_USE_BLAS EIGEN_USE_LAPACKE)
  endif()
  set_target_properties(${_target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME snaprom_${name})
  add_library(snaprom::${name} ALIAS ${_target})
  set(SNAPROM_AREAS ${SNAPROM_AREAS} ${_target} PARENT_SCOPE)
endfunction()
