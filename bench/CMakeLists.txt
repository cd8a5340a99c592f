# Benchmarks: every bench/<name>_bench.cc becomes an executable bench_<name> linked to the whole
# library and Google Benchmark. They measure and print ratios against a baseline run in the same
# process; they are never part of the test suite.
find_package(benchmark QUIET)
file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(_f ${_src})
  get_filename_component(_name ${_f} NAME_WE)
  string(REGEX REPLACE "_bench$" "" _name ${_name})
  add_executable(bench_${_name} ${_f})
  target_link_libraries(bench_${_name} PRIVATE snaprom)
  if(TARGET benchmark::benchmark)
    target_link_libraries(bench_${_name} PRIVATE benchmark::benchmark)
  endif()
  target_compile_definitions(bench_${_name} PRIVATE SNAPROM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  snaprom_warnings(bench_${_name})
endforeach()
# bench_mpi runs the CLI under mpirun (issue 15).
if(TARGET bench_mpi)
  if(TARGET snaprom_cli)
    add_dependencies(bench_mpi snaprom_cli)
    target_compile_definitions(bench_mpi PRIVATE SNAPROM_CLI="$<TARGET_FILE:snaprom_cli>")
  endif()
  target_compile_definitions(bench_mpi PRIVATE SNAPROM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
