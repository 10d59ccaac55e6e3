// Synthetic human tremor and sensor noise, to test that the pipeline is robust to them.
#pragma once

#include <cstdint>

#include "common/teach/demonstration.h"

namespace virep::teach {

/// Physiological tremor (8-12 Hz, 0.1-0.5 mm) plus white sensor noise. Each axis gets a sine of
/// random frequency, amplitude and phase in the given ranges whose frequency and amplitude
/// drift slowly (as real tremor does), plus Gaussian noise. SI units.
struct TremorParams {
  std::uint64_t seed{1};
  double min_frequency{8.0};
  double max_frequency{12.0};
  double min_amplitude{0.1e-3};
  double max_amplitude{0.5e-3};
  double noise_sigma{0.02e-3};          ///< Position noise (m), per axis and sample.
  double angular_noise_sigma{0.05 * M_PI / 180.0};  ///< Orientation noise (rad).
};

/// Returns `demo` with tremor and noise added to every device pose. Deterministic for a seed.
Demonstration AddTremor(const Demonstration& demo, const TremorParams& params);

}  // namespace virep::teach
