virep_add_test(paper_table1_test SRCS paper_table1_test.cc DEPS virep::io virep::teach)
virep_add_test(cli_test SRCS cli_test.cc DEPS virep::io)
target_compile_definitions(cli_test PRIVATE VIREP_CLI="$<TARGET_FILE:virep>")
add_dependencies(cli_test virep)
