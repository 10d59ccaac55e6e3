# Client side: the `virep` CLI now; virep-teach and virep-robot (DDS) arrive with live teaching.
add_executable(virep cli/virep_main.cc)
target_link_libraries(virep PRIVATE virep::io virep::teach virep::warnings)
