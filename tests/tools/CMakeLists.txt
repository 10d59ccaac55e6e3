add_executable(make_paper_demo make_paper_demo.cc)
target_link_libraries(make_paper_demo PRIVATE virep_test_utilities virep::warnings)
add_executable(record_stream record_stream.cc)
target_link_libraries(record_stream PRIVATE virep::storage virep::warnings)
