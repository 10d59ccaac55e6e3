add_executable(make_paper_demo make_paper_demo.cc)
target_link_libraries(make_paper_demo PRIVATE virep_test_utilities virep::warnings)
add_executable(record_stream record_stream.cc)
target_link_libraries(record_stream PRIVATE virep::storage virep::warnings)
# The URScript-subset controller that runs generated .script files on the simulated cell.
add_library(virep_urscript_sim urscript/urscript_sim.cc)
target_link_libraries(virep_urscript_sim PUBLIC virep::exec PRIVATE Threads::Threads virep::warnings)
