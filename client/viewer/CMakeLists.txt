# The 3D view (issue 13): a page rendered with three.js. npm installs the pinned front-end
# packages (package-lock.json) into the build tree at build time, esbuild bundles the page's
# script with three.js into one file, and the bundle is compiled into the library: the
# `virep` binary writes self-contained report pages and serves the view with no files beside it.
set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
set(src ${CMAKE_CURRENT_SOURCE_DIR})
set(bundle ${CMAKE_CURRENT_BINARY_DIR}/view.bundle.js)
set(assets ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)
virep_npm_ci(VIEWER ${src} ${CMAKE_CURRENT_BINARY_DIR} "three.js and esbuild for the 3D view")
add_custom_command(OUTPUT ${bundle}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${npm_dir}/node_modules
          ${npm_dir}/node_modules/.bin/esbuild ${src}/page/view.js --bundle --format=esm --minify
          --target=es2020 --log-level=warning --outfile=${bundle}
  DEPENDS ${src}/page/view.js ${VIEWER_NPM_STAMP}
  COMMENT "esbuild: the view's script with three.js" VERBATIM)
add_custom_command(OUTPUT ${assets}
  COMMAND ${CMAKE_COMMAND} -DOUT=${assets} -DHTML=${src}/page/index.html -DJS=${bundle} -P ${src}/embed_assets.cmake
  DEPENDS ${src}/page/index.html ${bundle} ${src}/embed_assets.cmake VERBATIM)

# The assets alone, without -Wpedantic: a page is a longer string literal than C++ promises.
add_library(virep_viewer_assets STATIC ${assets})
add_library(virep_viewer page.cc)
add_library(virep::viewer ALIAS virep_viewer)
target_include_directories(virep_viewer PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(virep_viewer PRIVATE virep_viewer_assets virep::warnings)

# Serving the view (loopback by default; cpp-httplib, Debian libcpp-httplib-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(virep_viewer_http http_view.cc event_hub.cc)
add_library(virep::viewer_http ALIAS virep_viewer_http)
target_include_directories(virep_viewer_http PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(virep_viewer_http PUBLIC virep::base PRIVATE PkgConfig::HTTPLIB Threads::Threads virep::warnings)
