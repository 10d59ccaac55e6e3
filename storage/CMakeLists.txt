# The archive: Store interface, SQLite implementation, 1 kHz recorder. SQLite stays PRIVATE.

find_package(Threads REQUIRED)
add_library(virep_storage sqlite/sqlite_store.cc recorder.cc archive.cc archive_json.cc)
add_library(virep::storage ALIAS virep_storage)
target_include_directories(virep_storage PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(virep_storage PUBLIC virep::base virep::teach virep::io Threads::Threads
                      PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json virep::warnings)
