# libFuzzer targets (clang): cmake -DVIREP_BUILD_FUZZ=ON with CC=clang CXX=clang++.
foreach(target fuzz_scene fuzz_demo_csv)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE virep::io virep::warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
