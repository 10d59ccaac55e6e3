virep_add_test(base_tests
  SRCS common/base/status_test.cc common/base/sha256_test.cc
  DEPS virep::base)
virep_add_test(geometry_tests
  SRCS common/geometry/pose_test.cc common/geometry/convex_polyhedron_test.cc
       common/geometry/segment_distance_test.cc
  DEPS virep::geometry)
virep_add_test(world_tests SRCS common/world/scene_test.cc common/world/object_tree_test.cc DEPS virep::world)
virep_add_test(dlo_tests
  SRCS common/dlo/dlo_test.cc common/dlo/held_stiffness_test.cc common/dlo/elastic_rod_test.cc common/dlo/contact_settling_test.cc common/dlo/internal/envelope_ldlt_test.cc
       common/dlo/haptic_device_test.cc
  DEPS virep::dlo)
virep_add_test(contact_tests
  SRCS common/contact/classification_test.cc common/contact/composite_test.cc
       common/contact/selection_test.cc common/contact/state_test.cc
  DEPS virep::contact)
virep_add_test(teach_tests
  SRCS common/teach/runs_test.cc common/teach/transitions_test.cc common/teach/skills_test.cc
       common/teach/tremor_test.cc common/teach/pipeline_test.cc
       common/teach/session_test.cc common/teach/plausibility_test.cc common/teach/review_test.cc
  DEPS virep::teach virep::io)
virep_add_test(program_tests SRCS common/program/program_test.cc DEPS virep::program)
virep_add_test(codegen_tests SRCS common/program/emit_test.cc common/program/validate_test.cc DEPS virep::codegen virep::io)
virep_add_test(urscript_meaning_tests SRCS common/program/urscript_meaning_test.cc DEPS virep_urscript_sim virep::codegen virep::io)
virep_add_test(exec_tests SRCS common/exec/executor_test.cc common/exec/feature_test.cc DEPS virep::exec virep::io)
virep_add_test(io_tests
  SRCS common/io/scene_io_test.cc common/io/demo_csv_test.cc common/io/analysis_json_test.cc
       common/io/program_json_test.cc common/io/review_json_test.cc common/io/device_io_test.cc
  DEPS virep::io nlohmann_json::nlohmann_json)
virep_add_test(storage_tests
  SRCS storage/sqlite_store_test.cc storage/write_gate_test.cc storage/recorder_test.cc storage/archive_test.cc
  DEPS virep::archive SQLite::SQLite3)
# Own binary: it replaces the global operator new to count allocations.
virep_add_test(tick_allocation_tests SRCS common/teach/tick_allocation_test.cc
  DEPS virep::teach virep::io virep::storage)
virep_add_test(cli_tests SRCS client/cli/cli_common_test.cc DEPS virep_archive_cli)
virep_add_test(client_tests SRCS client/teach/safety_test.cc client/teach/passivity_test.cc client/teach/spacemouse_test.cc
  client/teach/force_dimension_test.cc DEPS virep::client)
virep_add_test(server_tests SRCS server/admission_test.cc server/scheduling_test.cc server/tick_lateness_test.cc DEPS virep_server_admission)
virep_add_test(viewer_tests SRCS client/viewer/page_test.cc DEPS virep::viewer)
if(VIREP_HAVE_DDS)
  virep_add_test(proto_tests SRCS proto/wire_test.cc DEPS virep::proto_sim)
endif()
