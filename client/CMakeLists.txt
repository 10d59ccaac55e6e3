# Client side: the `virep` CLI now; virep-teach and virep-robot (DDS) arrive with live teaching.
add_executable(virep cli/virep_main.cc cli/archive_cmd.cc)
target_include_directories(virep PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(virep PRIVATE virep::io virep::teach virep::archive virep::warnings)
