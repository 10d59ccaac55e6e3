# Browser tests of the 3D view in Debian's headless Chromium, driven by playwright-core (npm,
# pinned by package-lock.json, installed into the build tree at build time).
find_program(VIREP_NODE node REQUIRED)
find_program(VIREP_CHROMIUM chromium PATHS /usr/bin)
if(NOT VIREP_CHROMIUM)
  # The test then fails and says so (deploy/setup.sh installs it); it is never skipped.
  set(VIREP_CHROMIUM /usr/bin/chromium)
endif()
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(src ${CMAKE_CURRENT_SOURCE_DIR})
virep_npm_ci(BROWSER ${src} ${CMAKE_CURRENT_BINARY_DIR} "playwright-core for the browser tests")
add_custom_target(browser_test_modules ALL DEPENDS ${BROWSER_NPM_STAMP})

function(virep_browser_test name script)
  add_test(NAME ${name}
    COMMAND ${VIREP_NODE} ${src}/${script} --virep $<TARGET_FILE:virep> --chromium ${VIREP_CHROMIUM}
            --modules ${npm_dir}/node_modules --scene ${PROJECT_SOURCE_DIR}/deploy/scenes/paper-fig4.json
            --demo ${PROJECT_SOURCE_DIR}/deploy/demos/paper-fig4.csv --out ${CMAKE_CURRENT_BINARY_DIR}/artefacts/${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endfunction()
virep_browser_test(BrowserReviewTest review_test.mjs)
virep_browser_test(BrowserArchiveViewTest archive_view_test.mjs)
if(VIREP_HAVE_DDS)
  add_test(NAME BrowserLiveViewTest
    COMMAND ${VIREP_NODE} ${src}/live_view_test.mjs --virep $<TARGET_FILE:virep> --server $<TARGET_FILE:virep-server>
            --teach $<TARGET_FILE:virep-teach> --chromium ${VIREP_CHROMIUM} --modules ${npm_dir}/node_modules
            --scene ${PROJECT_SOURCE_DIR}/deploy/scenes/paper-fig4.json
            --demo ${PROJECT_SOURCE_DIR}/deploy/demos/paper-fig4.csv --out ${CMAKE_CURRENT_BINARY_DIR}/artefacts/BrowserLiveViewTest)
  add_test(NAME BrowserVirtualDeviceTest
    COMMAND ${VIREP_NODE} ${src}/virtual_device_test.mjs --virep $<TARGET_FILE:virep> --server $<TARGET_FILE:virep-server>
            --teach $<TARGET_FILE:virep-teach> --chromium ${VIREP_CHROMIUM} --modules ${npm_dir}/node_modules
            --scene ${PROJECT_SOURCE_DIR}/deploy/scenes/paper-fig4.json
            --out ${CMAKE_CURRENT_BINARY_DIR}/artefacts/BrowserVirtualDeviceTest)
  # DDS on loopback like the e2e tests: one at a time.
  set_tests_properties(BrowserLiveViewTest BrowserVirtualDeviceTest PROPERTIES TIMEOUT 300
                       RESOURCE_LOCK dds_loopback_domains RUN_SERIAL TRUE)
endif()
