// Client-side force rendering over a slow link (dlo-and-haptics.md §5.3: "render
// F = w0 + K_loc (x_d - x_d0) through the client's own coupling at 1 kHz"). The server sends
// the force w0 it computed from the pose it used (at device position x0) and the local
// stiffness K of what the gripper touches; between its updates the station renders
// F(x) = w0 - K ((x - x0) . n) n along the force's direction n = w0 / |w0|, never pulling
// (n . F >= 0). A delayed linear wall so becomes the undelayed one: with w0 = -K x0,
// F = -K x whatever the delay. Moving along the surface changes nothing (no local friction).
// Pure logic; the server's stiffness is taken as it comes only if finite and >= 0.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace virep::client {

class LocalForceModel {
 public:
  /// The server's force w0 (N) for the device position x0 (m) and its stiffness (N/m; not
  /// finite or negative: 0, and counted).
  void Update(const Eigen::Vector3d& w0, const Eigen::Vector3d& x0, double stiffness);
  /// The force at device position x.
  Eigen::Vector3d Render(const Eigen::Vector3d& x) const;
  const Eigen::Vector3d& w0() const { return w0_; }
  long refused_stiffness() const { return refused_; }

 private:
  Eigen::Vector3d w0_{Eigen::Vector3d::Zero()}, x0_{Eigen::Vector3d::Zero()};
  double k_{0.0};
  long refused_{0};
};

/// The device positions of the last `capacity` poses sent, by seq: the server's force echoes
/// the seq of the pose it used, which anchors the local model at that pose's position.
class SentPoses {
 public:
  explicit SentPoses(std::size_t capacity = 4096) : ring_(capacity) {}
  void Record(std::uint64_t seq, const Eigen::Vector3d& x) { ring_[seq % ring_.size()] = {seq, x}; }
  /// The position sent with `seq`; `otherwise` if it was never sent or is older than the capacity.
  Eigen::Vector3d At(std::uint64_t seq, const Eigen::Vector3d& otherwise) const {
    const Entry& e = ring_[seq % ring_.size()];
    return e.seq == seq && seq != 0 ? e.x : otherwise;
  }

 private:
  struct Entry {
    std::uint64_t seq{0};
    Eigen::Vector3d x{Eigen::Vector3d::Zero()};
  };
  std::vector<Entry> ring_;
};

/// What the station commands: the safety chain's server force `f_safe` (the watchdog holds,
/// fades or ramps w0) plus the local model's correction at x, scaled as the chain scaled w0 (a
/// silent server fades the correction too), clamped to `max_force`.
Eigen::Vector3d WithLocalCorrection(const Eigen::Vector3d& f_safe, const LocalForceModel& model, const Eigen::Vector3d& x,
                                    double max_force);

}  // namespace virep::client
