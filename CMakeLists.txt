# ViRep: virtual robot programming for deformable linear objects.
cmake_minimum_required(VERSION 3.22)
project(virep VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(VIREP_BUILD_TESTS "Build the unit and integration tests" ON)
option(VIREP_BUILD_BENCH "Build virep-bench (needs Google Benchmark)" ON)
option(VIREP_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(VIREP_WERROR "Treat warnings as errors" OFF)
option(VIREP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VIREP_TSAN "Build with ThreadSanitizer" OFF)

find_program(VIREP_CCACHE ccache)
if(VIREP_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${VIREP_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VIREP_CCACHE})
endif()

# Warnings live on one INTERFACE target that every module links PRIVATE.
add_library(virep_warnings INTERFACE)
add_library(virep::warnings ALIAS virep_warnings)
target_compile_options(virep_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${VIREP_WERROR}>:-Werror>)
# GCC 12 reports -Wrestrict inside libstdc++'s std::string operator+ once it is inlined at -O3
# (GCC bug 105329, fixed in GCC 13); it is a false positive in the library, not in our code.
target_compile_options(virep_warnings INTERFACE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

if(VIREP_BUILD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VIREP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(VIREP_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(Qhull REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
# CLI11 (Debian libcli11-dev, header-only): the one argument parser of every executable.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_package(spdlog QUIET)

# Front-end packages (the 3D view, the browser tests) come from npm, pinned by the
# package-lock.json beside the package.json in SRC_DIR, installed into BIN_DIR/npm at build
# time (never into the source tree). Sets <prefix>_NPM_STAMP to the file that marks the install.
function(virep_npm_ci prefix src_dir bin_dir what)
  find_program(VIREP_NPM npm)
  if(NOT VIREP_NPM)
    message(FATAL_ERROR "npm not found: ${what} needs Node.js and npm (deploy/setup.sh installs them)")
  endif()
  set(npm_dir ${bin_dir}/npm)
  add_custom_command(OUTPUT ${npm_dir}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${npm_dir}
    COMMAND ${CMAKE_COMMAND} -E copy ${src_dir}/package.json ${src_dir}/package-lock.json ${npm_dir}
    COMMAND ${VIREP_NPM} ci --no-audit --no-fund --loglevel=error --prefix ${npm_dir}
    DEPENDS ${src_dir}/package.json ${src_dir}/package-lock.json
    COMMENT "npm ci: ${what}" VERBATIM)
  set(${prefix}_NPM_STAMP ${npm_dir}/node_modules/.package-lock.json PARENT_SCOPE)
endfunction()

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(storage)
add_subdirectory(server)
add_subdirectory(client)

if(VIREP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VIREP_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
