# The Python module `snaprom` (pybind11): build/python/snaprom/ holds the package (the .py files of
# python/snaprom copied, plus the compiled _snaprom extension), so that
#   PYTHONPATH=build/python /usr/bin/python3 -c "import snaprom"
# works after the normal build. Its pytest suite is registered with ctest (label integration).
set(_py_tests test_dataset test_fit_simulate test_state_space test_studies test_example)

if(NOT SNAPROM_PYTHON_ENABLED)
  if(SNAPROM_BUILD_TESTS)
    foreach(_t ${_py_tests})
      add_test(NAME python.${_t}
               COMMAND ${CMAKE_COMMAND} -E echo "SKIPPED: the Python module is not built (${SNAPROM_PYTHON_REASON})")
      set_tests_properties(python.${_t} PROPERTIES LABELS "integration;python"
                           SKIP_REGULAR_EXPRESSION "SKIPPED:")
    endforeach()
  endif()
  return()
endif()

file(GLOB _py_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
# NO_EXTRAS: no LTO (slow serial link here, and it would act on the library's duplicate type names)
pybind11_add_module(snaprom_python MODULE NO_EXTRAS ${_py_src})
target_link_libraries(snaprom_python PRIVATE snaprom nlohmann_json::nlohmann_json)
target_compile_definitions(snaprom_python PRIVATE SNAPROM_VERSION="${PROJECT_VERSION}")
snaprom_warnings(snaprom_python)
set(SNAPROM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(snaprom_python PROPERTIES OUTPUT_NAME _snaprom
                      LIBRARY_OUTPUT_DIRECTORY ${SNAPROM_PYTHON_DIR}/snaprom)
# The pure-Python part of the package next to the extension (copied at build time, so edits show).
file(GLOB _py_pkg CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/snaprom/*.py)
foreach(_f ${_py_pkg})
  get_filename_component(_n ${_f} NAME)
  add_custom_command(TARGET snaprom_python POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_f} ${SNAPROM_PYTHON_DIR}/snaprom/${_n})
endforeach()
if(SNAPROM_PYTHON_INSTALL_DIR)  # set by setup.py (pip install): where the wheel is assembled
  install(TARGETS snaprom_python LIBRARY DESTINATION ${SNAPROM_PYTHON_INSTALL_DIR}/snaprom COMPONENT python)
endif()

if(TARGET snaprom_cli)
  set(_cli "$<TARGET_FILE:snaprom_cli>")
else()
  set(_cli "")
endif()
if(SNAPROM_BUILD_TESTS)
  # pytest is a test-only dependency: the tests skip with a message when it is missing.
  foreach(_t ${_py_tests})
    add_test(NAME python.${_t}
             COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_pytest.py
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/${_t}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.${_t} PROPERTIES LABELS "integration;python" TIMEOUT 300
        SKIP_RETURN_CODE 77
        ENVIRONMENT "PYTHONPATH=${SNAPROM_PYTHON_DIR};SNAPROM_CLI=${_cli};SNAPROM_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg;OMP_NUM_THREADS=1")
  endforeach()
endif()
