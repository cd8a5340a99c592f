include(CMakePackageConfigHelpers)
install(TARGETS snaprom ${SNAPROM_AREAS} EXPORT snapromTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/snaprom)
foreach(_dir libsrc/core libsrc/io libsrc/linalg libsrc/gramian libsrc/rom libsrc/lpv libsrc/mor
             libsrc/mpc libsrc/signals libsrc/report libsrc/studies)
  get_filename_component(_leaf ${_dir} NAME)
  install(DIRECTORY ${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/snaprom/${_leaf}
          FILES_MATCHING PATTERN "*.h" PATTERN "internal" EXCLUDE)
endforeach()
install(DIRECTORY solvers/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/snaprom/solvers
        FILES_MATCHING PATTERN "*.h" PATTERN "internal" EXCLUDE)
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
