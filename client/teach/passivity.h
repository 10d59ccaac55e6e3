// Time-domain passivity observer and controller (Hannaford & Ryu 2002; dlo-and-haptics.md §5.3)
// on the force rendered to the device against the device's velocity: the observer integrates
// the energy the user put into the rendered environment, E(n) = T sum_k (-f(k) . v(k)); when a
// force would make E negative (the environment giving back more than it got, as a delayed stiff
// contact does), the controller adds just enough damping along the velocity to keep E at zero.
// It only ever removes energy. Pure logic, the caller gives velocity and period.
#pragma once

#include <Eigen/Core>

namespace virep::client {

class PassivityController {
 public:
  /// Returns the force to render instead of `f` (N) for device velocity `v` (m/s) over one
  /// period `T` (s).
  Eigen::Vector3d Apply(const Eigen::Vector3d& f, const Eigen::Vector3d& v, double T);
  /// The observed energy after control (J): never below zero (up to rounding).
  double energy() const { return energy_; }
  /// How many periods needed damping.
  long active_periods() const { return active_; }
  /// The largest damping added (N s/m).
  double max_damping() const { return max_alpha_; }
  void Reset() { *this = PassivityController{}; }

 private:
  double energy_{0.0};
  long active_{0};
  double max_alpha_{0.0};
};

}  // namespace virep::client
