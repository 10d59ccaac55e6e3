find_package(GTest REQUIRED)
include(GoogleTest)

function(virep_add_test name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} virep_test_utilities GTest::gtest_main
                        virep::warnings)
  target_compile_definitions(${name} PRIVATE VIREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_library(virep_test_utilities utilities/paper_demo.cc utilities/compare.cc utilities/scenes.cc)
target_compile_definitions(virep_test_utilities PRIVATE VIREP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(virep_test_utilities PUBLIC virep::teach virep::io GTest::gtest
                      PRIVATE virep::warnings)

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(tools)
add_subdirectory(e2e)
add_subdirectory(browser)
if(VIREP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

add_test(NAME lint.core_include_rules
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_includes.sh ${PROJECT_SOURCE_DIR})
add_test(NAME lint.include_rules_catch_planted_includes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lint/check_includes_selftest.sh ${PROJECT_SOURCE_DIR})
# A process that only records (the recorder tool) links no pipeline code.
add_test(NAME lint.recorder_links_no_pipeline
         COMMAND bash -c "! nm -C \"$<TARGET_FILE:record_stream>\" | grep -qE 'virep::teach::|virep::dlo::|virep::contact::'")
