// A stand-in for spacenavd on one connection, for tests of the SpaceMouse driver: listens on
// a UNIX socket in the temp directory (point $SPNAV_SOCKET at path()), answers libspnav's
// protocol request with protocol 0, then sends the daemon's events (8 x int32: type, then
// x, y, z, rx, ry, rz, period for motion; button number for a press).
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace virep::testing {

class FakeSpacenavd {
 public:
  explicit FakeSpacenavd(const std::string& name = "spnav") {
    path_ = (std::filesystem::temp_directory_path() / ("virep-" + name + "-" + std::to_string(getpid()) + ".sock")).string();
    std::filesystem::remove(path_);
    listen_ = socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path_.c_str(), sizeof addr.sun_path - 1);
    EXPECT_EQ(bind(listen_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    EXPECT_EQ(listen(listen_, 1), 0);
    accept_ = std::thread([this] {
      pollfd pending{listen_, POLLIN, 0};
      if (poll(&pending, 1, 20000) != 1) return;  // No client within 20 s: the test fails, not hangs.
      client_ = accept(listen_, nullptr, nullptr);
      std::int32_t request = 0;
      if (read(client_, &request, sizeof request) == sizeof request) {
        const std::int32_t v0 = request & ~0xff;  // Same request, protocol 0.
        (void)!write(client_, &v0, sizeof v0);
      }
    });
  }
  ~FakeSpacenavd() {
    if (accept_.joinable()) accept_.join();
    if (client_ >= 0) close(client_);
    close(listen_);
    std::filesystem::remove(path_);
  }
  const std::string& path() const { return path_; }
  /// Waits for libspnav's connection and protocol request; false if none came.
  bool Connected() {
    if (accept_.joinable()) accept_.join();
    return client_ >= 0;
  }
  void Motion(int x, int y, int z, int rx, int ry, int rz) { Send({0, x, y, z, rx, ry, rz, 16}); }
  void Press(int button) { Send({1, button, 0, 0, 0, 0, 0, 0}); }
  void Hangup() {
    close(client_);
    client_ = -1;
  }

 private:
  void Send(const std::array<std::int32_t, 8>& ev) {
    ASSERT_GE(client_, 0);
    ASSERT_EQ(write(client_, ev.data(), sizeof ev), 32);
  }
  std::string path_;
  int listen_{-1}, client_{-1};
  std::thread accept_;
};

}  // namespace virep::testing
