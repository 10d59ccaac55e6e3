#include "common/teach/tremor.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace virep::teach {

Demonstration AddTremor(const Demonstration& demo, const TremorParams& params) {
  std::mt19937_64 rng(params.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto lerp = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  // Per axis: base frequency, amplitude, phase, and a slow (0.2-0.5 Hz) drift of both.
  double f[3], a[3], phase[3], drift_f[3], drift_phase[3];
  for (int i = 0; i < 3; ++i) {
    f[i] = lerp(params.min_frequency, params.max_frequency);
    a[i] = lerp(params.min_amplitude, params.max_amplitude);
    phase[i] = lerp(0.0, 2.0 * M_PI);
    drift_f[i] = lerp(0.2, 0.5);
    drift_phase[i] = lerp(0.0, 2.0 * M_PI);
  }
  const double f_mid = 0.5 * (params.min_frequency + params.max_frequency);
  const double f_half = 0.5 * (params.max_frequency - params.min_frequency);
  const double a_mid = 0.5 * (params.min_amplitude + params.max_amplitude);
  const double a_half = 0.5 * (params.max_amplitude - params.min_amplitude);

  Demonstration out = demo;
  double theta[3] = {phase[0], phase[1], phase[2]};
  double t_prev = demo.samples.empty() ? 0.0 : demo.samples.front().t;
  for (auto& s : out.samples) {
    const double dt = s.t - t_prev;
    t_prev = s.t;
    Eigen::Vector3d offset;
    for (int i = 0; i < 3; ++i) {
      const double wobble = std::sin(2.0 * M_PI * drift_f[i] * s.t + drift_phase[i]);
      // Frequency and amplitude wander inside their ranges; integrate the phase.
      const double fi = std::clamp(f[i] + 0.5 * f_half * wobble, f_mid - f_half, f_mid + f_half);
      const double ai = std::clamp(a[i] + 0.5 * a_half * wobble, a_mid - a_half, a_mid + a_half);
      theta[i] += 2.0 * M_PI * fi * dt;
      offset[i] = ai * std::sin(theta[i]) + params.noise_sigma * gauss(rng);
    }
    s.X_WD.translation() += offset;
    if (params.angular_noise_sigma > 0) {
      const Eigen::Vector3d w(gauss(rng), gauss(rng), gauss(rng));
      const Eigen::AngleAxisd dR(params.angular_noise_sigma * w.norm(),
                                 w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitZ());
      s.X_WD.linear() = dR.toRotationMatrix() * s.X_WD.linear();
    }
  }
  return out;
}

}  // namespace virep::teach
