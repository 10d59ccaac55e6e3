// Client-side force rendering over a slow link (dlo-and-haptics.md §5.3: "render
// F = w0 + K_loc (x_d - x_d0) through the client's own coupling at 1 kHz"). The server sends
// the force w0 it computed from the pose it used (at device position x0), the local stiffness
// K of what the gripper touches and its axis n: the direction in which the contacts push
// (their normal, not the total force, which also carries the cable's weight and friction; no
// axis: the force's direction). Between updates the station renders
// F(x) = w0 + max(-K ((x - x0) . n), -max(0, w0 . n)) n: pressed further in, more push; let
// go, the push along n fades to zero and never turns into a pull (nor adds one where w0 pulls
// against n, as a hanging cable's weight does). A delayed linear wall so becomes the undelayed
// one: with w0 = -K x0, F = -K x whatever the delay. Moving along the surface changes nothing
// (no local friction). Pure logic; the server's stiffness and axis are taken as they come only
// if finite, K >= 0 and the axis a unit vector (or zero).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace virep::client {

class LocalForceModel {
 public:
  /// The server's force w0 (N) for the device position x0 (m; either not finite: nothing is
  /// rendered until the next update), its stiffness (N/m; not finite or negative: 0, and
  /// counted) and the stiffness's axis (unit; zero: along w0; not finite or not unit: along
  /// w0, and counted).
  void Update(const Eigen::Vector3d& w0, const Eigen::Vector3d& x0, double stiffness,
              const Eigen::Vector3d& axis = Eigen::Vector3d::Zero());
  /// The force at device position x.
  Eigen::Vector3d Render(const Eigen::Vector3d& x) const;
  const Eigen::Vector3d& w0() const { return w0_; }
  long refused_stiffness() const { return refused_; }
  long refused_axis() const { return refused_axis_; }

 private:
  Eigen::Vector3d w0_{Eigen::Vector3d::Zero()}, x0_{Eigen::Vector3d::Zero()};
  Eigen::Vector3d axis_{Eigen::Vector3d::Zero()};
  long refused_axis_{0};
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
