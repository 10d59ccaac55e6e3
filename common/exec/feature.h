// The piecewise linear feature L(a,b,c,d) of `contact-states.md` §5.5, fitted to the detection
// signal S over the travelled distance lambda of a guarded move:
//   S(lambda) = s0 + a (lambda - lambda0)                    lambda < lambda0
//             = s0 + c (lambda - lambda0) / d                lambda0 <= lambda < lambda0 + d
//             = s0 + c + b (lambda - lambda0 - d)            lambda >= lambda0 + d
// A least-squares fit over candidate (lambda0, d), against one line (H0). It characterises the
// transition a threshold detected: where it began, its slope change (a kink: a contact's
// stiffness), its level change (a step) and whether its signs are the expected ones.
#pragma once

#include <string>
#include <vector>

namespace virep::exec {

struct FeatureFit {
  bool ok{false};  ///< Enough samples on both sides of a candidate lambda0.
  double lambda0{0.0};  ///< m of travel where the transition began.
  double a{0.0};        ///< N/m before.
  double b{0.0};        ///< N/m after.
  double c{0.0};        ///< N over the width d.
  double d{0.0};        ///< m
  double s0{0.0};       ///< N at lambda0.
  double rss_line{0.0};  ///< Residual sum of squares of one line (H0), N^2.
  double rss{0.0};       ///< Of the template (H1), N^2.
  /// "step" (d <= d_max and |Jump| >= h_c), "kink" (less), "ramp" (d > d_max). Of fits within
  /// 2 % of the best residual the narrowest d is taken.
  std::string shape;
};

/// The level change over the width d beyond what either slope explains: c - a d or c - b d,
/// whichever is smaller (a kink is also a change over d that goes on with the slope before, or
/// already has the slope after).
double Jump(const FeatureFit& fit);

/// Fits L to samples (lambda_i, s_i), lambda ascending. `d_max` (m): widest change that is still
/// a step; `h_c` (N): least level change of a step.
FeatureFit FitFeature(const std::vector<double>& lambda, const std::vector<double>& s, double d_max, double h_c);

/// The sign pattern of the transition a rule expects: a coming contact ("rise") makes S grow
/// faster after it (b > a); a going one ("unload") makes it grow while the load goes and level
/// off after (a > b); a step of either goes up (c > 0).
bool ExpectedSigns(const FeatureFit& fit, const std::string& rule);

}  // namespace virep::exec
