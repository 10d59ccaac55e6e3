# virep-server: sessions, 1 kHz haptic loops, archive over DDS (needs Fast DDS: see proto/).
# Admission by CPU cost and the tick threads' scheduling: no DDS, tested on their own.
add_library(virep_server_admission admission.cc scheduling.cc tick_lateness.cc)
target_include_directories(virep_server_admission PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(virep_server_admission PUBLIC virep::teach virep::io PRIVATE virep::warnings)
if(NOT VIREP_HAVE_DDS)
  return()
endif()
find_package(spdlog REQUIRED)
add_library(virep_server_lib live_session.cc server.cc archive_view.cc)
target_include_directories(virep_server_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(virep_server_lib PUBLIC virep_server_admission virep::proto_sim virep::archive virep_archive_cli virep::viewer_http spdlog::spdlog
                      PRIVATE nlohmann_json::nlohmann_json virep::warnings)
add_executable(virep-server main.cc)
target_link_libraries(virep-server PRIVATE virep_server_lib virep::warnings)
