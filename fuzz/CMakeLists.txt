# libFuzzer harnesses (SNAPROM_FUZZ=ON, clang only; see fuzz/README.md and scripts/fuzz.sh). The libraries
# are compiled with coverage instrumentation (-fsanitize=fuzzer-no-link, cmake/SnapromTargets.cmake) and
# ASan + UBSan when SNAPROM_SANITIZE=ON; each harness links libFuzzer's main.
foreach(_h mat csv npy dataset model)
  add_executable(fuzz_${_h} fuzz_${_h}.cc)
  target_link_libraries(fuzz_${_h} PRIVATE snaprom_io snaprom_lpv)
  snaprom_warnings(fuzz_${_h})
  target_compile_options(fuzz_${_h} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${_h} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_make_seeds make_seeds.cc)
target_link_libraries(fuzz_make_seeds PRIVATE snaprom_io snaprom_lpv)
snaprom_warnings(fuzz_make_seeds)
