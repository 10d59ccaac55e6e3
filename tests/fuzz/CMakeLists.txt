# libFuzzer targets (clang): cmake -DVIREP_BUILD_FUZZ=ON with CC=clang CXX=clang++.
foreach(target fuzz_scene fuzz_demo_csv fuzz_program)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE virep::io virep::warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_archive_import fuzz_archive_import.cc)
target_link_libraries(fuzz_archive_import PRIVATE virep::archive virep::io virep::warnings)
target_link_options(fuzz_archive_import PRIVATE -fsanitize=fuzzer)
# The archive commands without DDS (the remote path is the stub): the parser is the same.
add_executable(fuzz_cli_args fuzz_cli_args.cc ${PROJECT_SOURCE_DIR}/client/cli/archive_cmd.cc
               ${PROJECT_SOURCE_DIR}/client/cli/execute_cmd.cc ${PROJECT_SOURCE_DIR}/client/cli/cli_common.cc
               ${PROJECT_SOURCE_DIR}/client/cli/view_cmd.cc ${PROJECT_SOURCE_DIR}/client/cli/remote_archive_stub.cc)
target_include_directories(fuzz_cli_args PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_cli_args PRIVATE virep::archive virep::io virep::codegen virep::exec virep::viewer
                      virep::viewer_http virep::warnings)
target_link_options(fuzz_cli_args PRIVATE -fsanitize=fuzzer)
