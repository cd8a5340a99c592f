# Install step (cmake/SnapromInstall.cmake): in the installed public headers under
# <prefix>/${SNAPROM_REWRITE_DIR}, #include "<area>/x.h" becomes #include "snaprom/<area>/x.h", so
# that <prefix>/include is the consumers' only include root.
if(IS_ABSOLUTE "${SNAPROM_REWRITE_DIR}")
  set(_root "$ENV{DESTDIR}${SNAPROM_REWRITE_DIR}")
else()
  set(_root "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/${SNAPROM_REWRITE_DIR}")
endif()
file(GLOB_RECURSE _headers "${_root}/*.h")
foreach(_h ${_headers})
  file(READ "${_h}" _text)
  string(REGEX REPLACE "#include \"(${SNAPROM_REWRITE_AREAS})/" "#include \"snaprom/\\1/" _new "${_text}")
  if(NOT _new STREQUAL _text)
    file(WRITE "${_h}" "${_new}")
  endif()
endforeach()
