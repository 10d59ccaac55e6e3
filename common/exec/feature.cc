#include "common/exec/feature.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace virep::exec {

namespace {

constexpr size_t kMaxSamples = 300;   // Decimated to at most this many (the fit's cost).
constexpr int kCandidates = 40;       // lambda0 candidates over the samples, then as many
constexpr int kRefine = 20;           // between the best one's neighbours.
constexpr size_t kMinSide = 3;        // Samples needed before lambda0 and after lambda0 + d.

struct Samples {
  Eigen::VectorXd lambda, s;
};

Samples Decimated(const std::vector<double>& lambda, const std::vector<double>& s) {
  const size_t n = std::min(lambda.size(), s.size());
  const size_t step = std::max<size_t>(1, (n + kMaxSamples - 1) / kMaxSamples);
  Samples out;
  out.lambda.resize(static_cast<Eigen::Index>(n / step));
  out.s.resize(out.lambda.size());
  for (Eigen::Index i = 0; i < out.lambda.size(); ++i) {
    out.lambda[i] = lambda[static_cast<size_t>(i) * step];
    out.s[i] = s[static_cast<size_t>(i) * step];
  }
  return out;
}

// Least squares y ~ X beta; returns the residual sum of squares.
double Solve(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, Eigen::VectorXd* beta) {
  *beta = X.colPivHouseholderQr().solve(y);
  return (y - X * *beta).squaredNorm();
}

// The template's design matrix at (lambda0, d): columns s0, a, c, b.
Eigen::MatrixXd Design(const Eigen::VectorXd& lambda, double lambda0, double d) {
  Eigen::MatrixXd X(lambda.size(), 4);
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    const double u = lambda[i] - lambda0;
    X(i, 0) = 1.0;
    X(i, 1) = u < 0 ? u : 0.0;
    X(i, 2) = u < 0 ? 0.0 : (d > 0 ? std::min(u / d, 1.0) : 1.0);
    X(i, 3) = u >= d ? u - d : 0.0;
  }
  return X;
}

// The best fit of one width d over lambda0 candidates: a coarse grid, then finer about the best.
FeatureFit BestAtWidth(const Samples& x, double d, const FeatureFit& line_only) {
  FeatureFit best = line_only;
  best.rss = std::numeric_limits<double>::infinity();
  Eigen::VectorXd beta;
  const auto try_at = [&](double lambda0) {
    const Eigen::Index before = (x.lambda.array() < lambda0).count();
    const Eigen::Index after = (x.lambda.array() >= lambda0 + d).count();
    if (before < static_cast<Eigen::Index>(kMinSide) || after < static_cast<Eigen::Index>(kMinSide)) return;
    const double rss = Solve(Design(x.lambda, lambda0, d), x.s, &beta);
    if (rss < best.rss) best = {true, lambda0, beta[1], beta[3], beta[2], d, beta[0], line_only.rss_line, rss, ""};
  };
  const Eigen::Index n = x.lambda.size();
  const double grid = (x.lambda[n - 1] - x.lambda[0]) / kCandidates;
  for (int k = 1; k < kCandidates; ++k) try_at(x.lambda[0] + grid * k);
  const double coarse = best.lambda0;
  for (int k = -kRefine; best.ok && k <= kRefine; ++k) try_at(coarse + grid * k / kRefine);
  return best;
}

}  // namespace

double Jump(const FeatureFit& f) {
  const double after_a = f.c - f.a * f.d, after_b = f.c - f.b * f.d;
  return std::abs(after_a) < std::abs(after_b) ? after_a : after_b;
}

FeatureFit FitFeature(const std::vector<double>& lambda, const std::vector<double>& s, double d_max, double h_c) {
  FeatureFit line_only;
  const Samples x = Decimated(lambda, s);
  const Eigen::Index n = x.lambda.size();
  if (n < static_cast<Eigen::Index>(2 * kMinSide + 1)) return line_only;
  Eigen::MatrixXd line(n, 2);
  line.col(0).setOnes();
  line.col(1) = x.lambda;
  Eigen::VectorXd beta;
  line_only.rss_line = Solve(line, x.s, &beta);
  // A wider change explains a kink as well (c = a d over the width): the narrowest width whose
  // fit is within kParsimony of the best one is taken.
  constexpr double kParsimony = 1.02;
  std::vector<FeatureFit> fits;
  double least = std::numeric_limits<double>::infinity();
  for (double d : {0.0, 0.5 * d_max, d_max, 4.0 * d_max}) {
    fits.push_back(BestAtWidth(x, d, line_only));
    if (fits.back().ok) least = std::min(least, fits.back().rss);
  }
  for (FeatureFit& f : fits) {
    if (!f.ok || f.rss > kParsimony * least + 1e-15) continue;
    f.shape = f.d > d_max ? "ramp" : (std::abs(Jump(f)) >= h_c ? "step" : "kink");
    return f;
  }
  line_only.rss = line_only.rss_line;
  return line_only;
}

bool ExpectedSigns(const FeatureFit& fit, const std::string& rule) {
  if (!fit.ok) return false;
  if (fit.shape == "step") return Jump(fit) > 0;
  if (rule == "rise") return fit.b > fit.a;
  if (rule == "unload") return fit.a > fit.b;
  return false;
}

}  // namespace virep::exec
