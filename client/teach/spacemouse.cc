#include "client/teach/spacemouse.h"

#include <atomic>
#include <cstdio>

#ifdef VIREP_HAVE_SPNAV
#include <spnav.h>
#include <sys/socket.h>
// Debian's spnav.h includes Xlib.h (its X11 protocol), whose macros clash with our names.
#undef Status
#undef Bool
#undef None
#undef Success
#undef True
#undef False
#endif

namespace virep::client {

Twist TwistFromSpaceMouse(const std::array<int, 6>& a, const VirtualDevice::Limits& limits) {
  const auto world = [](double x, double y, double z) { return Eigen::Vector3d(x, -z, y); };
  Twist t;
  t.v = world(a[0], a[1], a[2]) * (limits.max_speed / kSpaceMouseFullScale);
  t.w = world(a[3], a[4], a[5]) * (limits.max_rate / kSpaceMouseFullScale);
  return t;
}

#ifdef VIREP_HAVE_SPNAV
namespace {

std::atomic<bool> g_open{false};  // libspnav holds one connection per process.

class SpaceMouse final : public Device {
 public:
  SpaceMouse(const geometry::Pose& home, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
             VirtualDevice::Limits limits)
      : limits_(limits), motion_(home, lo, hi, limits) {}
  ~SpaceMouse() override {
    spnav_close();
    g_open = false;
  }

  bool Read(double t, DeviceSample* out) override {
    if (!lost_) Drain();
    // Every read refreshes the twist while the daemon lives (it sends events on change only).
    const Twist tw = lost_ ? Twist{} : TwistFromSpaceMouse(axes_, limits_);
    (void)motion_.SetTwist(tw.v, tw.w, grip_);
    motion_.Read(t, out);
    return !lost_;
  }
  void Command(const Eigen::Vector3d&) override {}  // No actuators.
  std::string name() const override { return "spacemouse"; }
  DeviceSample Home() override { return motion_.Home(); }

 private:
  void Drain() {
    spnav_event ev;
    while (spnav_poll_event(&ev) > 0) {
      if (ev.type == SPNAV_EVENT_MOTION) {
        axes_ = {ev.motion.x, ev.motion.y, ev.motion.z, ev.motion.rx, ev.motion.ry, ev.motion.rz};
      } else if (ev.type == SPNAV_EVENT_BUTTON && ev.button.press && ev.button.bnum == 0) {
        grip_ = !grip_;
      }
    }
    // libspnav reads 0 bytes from a closed connection as "no event": look for the end itself.
    char byte;
    if (recv(spnav_fd(), &byte, 1, MSG_PEEK | MSG_DONTWAIT) == 0) {
      lost_ = true;
      std::fprintf(stderr, "virep-teach: spacenavd closed the connection; the device holds still\n");
    }
  }

  const VirtualDevice::Limits limits_;
  VirtualDevice motion_;
  std::array<int, 6> axes_{};
  bool grip_{true};
  bool lost_{false};
};

}  // namespace

Result<std::unique_ptr<Device>> OpenSpaceMouse(const geometry::Pose& home, const Eigen::Vector3d& lo,
                                               const Eigen::Vector3d& hi, VirtualDevice::Limits limits) {
  if (g_open.exchange(true)) return Status::Unavailable("spacemouse: one is open already in this process");
  if (spnav_open() == -1) {
    g_open = false;
    return Status::Unavailable(
        "spacemouse: no spacenavd answers ($SPNAV_SOCKET, the socket of /etc/spnavrc, /var/run/spnav.sock)");
  }
  return std::unique_ptr<Device>(new SpaceMouse(home, lo, hi, limits));
}
#else
Result<std::unique_ptr<Device>> OpenSpaceMouse(const geometry::Pose&, const Eigen::Vector3d&, const Eigen::Vector3d&,
                                               VirtualDevice::Limits) {
  return Status::Unavailable("spacemouse: this build has no libspnav (Debian libspnav-dev)");
}
#endif

}  // namespace virep::client
