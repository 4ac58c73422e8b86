# libFuzzer targets, one per parser of user files (docs/ROBUSTNESS.md). Built only with
# -DDDPNAV_FUZZ=ON and a compiler that links -fsanitize=fuzzer (clang); scripts/fuzz.sh runs them.
add_library(ddpnav_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(ddpnav_fuzz_support PUBLIC ddpnav_bench)
foreach(target barn_text_world gazebo_world npy_path config sweep_jsonl)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE ddpnav_fuzz_support)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
