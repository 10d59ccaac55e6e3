// Temporary files for tests: unique per process, removed (with SQLite's -wal and -shm) first.
#pragma once

#include <unistd.h>

#include <string>

#include <gtest/gtest.h>

namespace virep::testing {

inline std::string FreshTempDb(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/" + name + "-" + std::to_string(::getpid()) + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) ::unlink((path + suffix).c_str());
  return path;
}

}  // namespace virep::testing
