include(CMakePackageConfigHelpers)
install(TARGETS snaprom ${SNAPROM_AREAS} EXPORT snapromTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Public headers only: every <area>/detail/ folder holds private headers (third-party wrappers such as
# io/detail/h5.h with <hdf5.h>, numerical helpers in snaprom::internal) that only the libraries'
# sources include (scripts/check_include_graph.py checks that no public header includes one).
set(SNAPROM_HEADER_AREAS core io linalg gramian rom lpv mor mpc signals report studies solvers)
foreach(_leaf ${SNAPROM_HEADER_AREAS})
  set(_dir libsrc/${_leaf})
  if(_leaf STREQUAL "solvers")
    set(_dir solvers)
  endif()
  install(DIRECTORY ${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/snaprom/${_leaf}
          FILES_MATCHING PATTERN "*.h" PATTERN "detail" EXCLUDE PATTERN "examples" EXCLUDE)
endforeach()
# One include root for consumers, <prefix>/include: the source tree includes "core/grid.h"
# (libsrc/ on the path), the installed headers "snaprom/core/grid.h" (rewritten here), so a
# consumer writes #include <snaprom/core/grid.h> and nothing else is on its path.
string(REPLACE ";" "|" _areas_regex "${SNAPROM_HEADER_AREAS}")
install(CODE "set(SNAPROM_REWRITE_AREAS \"${_areas_regex}\")
set(SNAPROM_REWRITE_DIR \"${CMAKE_INSTALL_INCLUDEDIR}/snaprom\")")
install(SCRIPT cmake/SnapromRewriteIncludes.cmake)
install(DIRECTORY matlab/ DESTINATION ${CMAKE_INSTALL_DATADIR}/snaprom/matlab)  # MATLAB/Octave functions
install(EXPORT snapromTargets NAMESPACE snaprom:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/snaprom)
configure_package_config_file(cmake/snapromConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/snapromConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/snaprom)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/snapromConfigVersion.cmake
    COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/snapromConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/snapromConfigVersion.cmake
              cmake/SnapromDependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/snaprom)
