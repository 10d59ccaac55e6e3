find_package(benchmark REQUIRED)
add_executable(virep-bench virep_bench.cc)
target_link_libraries(virep-bench PRIVATE virep::io virep::teach virep::exec virep::archive SQLite::SQLite3 virep_test_utilities
                      benchmark::benchmark virep::warnings)
target_compile_definitions(virep-bench PRIVATE VIREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A smoke run keeps the benchmark building and running; figures come from manual runs.
add_test(NAME bench.smoke COMMAND virep-bench --benchmark_min_time=0.01
         --benchmark_filter=BM_ContactFrame/|BM_AnalyzePaperDemo)
if(VIREP_HAVE_DDS)
  add_executable(virep-bench-net net_bench.cc)
  target_link_libraries(virep-bench-net PRIVATE virep_server_lib virep_test_utilities virep::warnings)
  target_compile_definitions(virep-bench-net PRIVATE VIREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Smoke run: echo, round trips and a capacity run with its stations' child process (loopback),
  # at the highest first domain (its capacity cases use domains above 213).
  add_test(NAME bench.net_smoke COMMAND virep-bench-net --samples 100 --domain 213 --sessions 2 --capacity-seconds 0.5)
  set_tests_properties(bench.net_smoke PROPERTIES TIMEOUT 120 RESOURCE_LOCK dds_loopback_domains RUN_SERIAL TRUE
                       FAIL_REGULAR_EXPRESSION "FAILED|INVALID"
                       PASS_REGULAR_EXPRESSION "2 sessions: tick lateness p50 [0-9.]+ p99 [0-9.]+ ms; force gaps: .* stations [0-9.]+\n.*2 sessions: tick lateness p50 [0-9.]+ p99 [0-9.]+ ms; force gaps: .* stations [0-9.]+")
  # The capacity runs beside a neighbour process that spins a thread (--neighbour-load).
  add_test(NAME bench.net_smoke_neighbour
           COMMAND virep-bench-net --samples 100 --domain 213 --sessions 1 --capacity-seconds 0.5 --neighbour-load 1)
  set_tests_properties(bench.net_smoke_neighbour PROPERTIES TIMEOUT 120 RESOURCE_LOCK dds_loopback_domains RUN_SERIAL TRUE
                       FAIL_REGULAR_EXPRESSION "FAILED|INVALID|did not start"
                       PASS_REGULAR_EXPRESSION "neighbour load: another process spins 1 thread.*1 sessions: tick lateness p50 [0-9.]+ p99 [0-9.inf]+ ms")
endif()
