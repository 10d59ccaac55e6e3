// 3x3 block arithmetic of the direct solve on column-major arrays (Eigen's layout of
// Matrix3d). Eigen's fixed-size expressions kept operands on the stack and re-read them with
// 16-byte loads that straddled earlier stores (a store-forwarding stall per block product);
// here a column is always written and read the same way (rows 0-1 as one 16-byte packet, row
// 2 alone), and the sums keep the roundings of Eigen 3.4's 3x3 product on SSE2 (rows 0-1:
// (p0 + p1) + p2; row 2: p0 + (p1 + p2)), so results are those of the Eigen expressions they
// replace, bit for bit. Internal to common/dlo.
#pragma once

#include <cstring>

namespace virep::dlo::internal {

using Packet2 = double __attribute__((vector_size(16)));

inline Packet2 Load2(const double* p) {
  Packet2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store2(double* p, Packet2 v) { std::memcpy(p, &v, sizeof v); }

/// dst = src.
inline void Copy3(const double* src, double* dst) {
  for (int c = 0; c < 3; ++c) {
    Store2(dst + 3 * c, Load2(src + 3 * c));
    dst[3 * c + 2] = src[3 * c + 2];
  }
}

/// out = (s a) b, or (s a) b^T when kTransposed (s = 1 multiplies exactly). out must not alias.
template <bool kTransposed>
inline void Product3(const double* a, double s, const double* b, double* out) {
  const Packet2 a0 = s * Load2(a), a1 = s * Load2(a + 3), a2 = s * Load2(a + 6);
  const double r0 = s * a[2], r1 = s * a[5], r2 = s * a[8];
  for (int c = 0; c < 3; ++c) {
    const double b0 = kTransposed ? b[c] : b[3 * c];
    const double b1 = kTransposed ? b[3 + c] : b[3 * c + 1];
    const double b2 = kTransposed ? b[6 + c] : b[3 * c + 2];
    Store2(out + 3 * c, (a0 * b0 + a1 * b1) + a2 * b2);
    out[3 * c + 2] = r0 * b0 + (r1 * b1 + r2 * b2);
  }
}

/// acc += sign (s a) b^T, sign = +1 or -1.
template <int kSign>
inline void AccumulateProductTransposed(const double* a, double s, const double* b, double* acc) {
  double p[9];
  Product3<true>(a, s, b, p);
  for (int c = 0; c < 3; ++c) {
    const Packet2 x = Load2(acc + 3 * c), y = Load2(p + 3 * c);
    Store2(acc + 3 * c, kSign > 0 ? x + y : x - y);
    acc[3 * c + 2] = kSign > 0 ? acc[3 * c + 2] + p[3 * c + 2] : acc[3 * c + 2] - p[3 * c + 2];
  }
}

/// acc += sign M x for a 3-vector x (rows 0-1 as a packet, as Eigen's 3x3 times 3x1).
template <int kSign>
inline void AccumulateMatrixVector(const double* m, const double* x, double* acc) {
  const Packet2 p = (Load2(m) * x[0] + Load2(m + 3) * x[1]) + Load2(m + 6) * x[2];
  const double r2 = m[2] * x[0] + (m[5] * x[1] + m[8] * x[2]);
  Store2(acc, kSign > 0 ? Load2(acc) + p : Load2(acc) - p);
  acc[2] = kSign > 0 ? acc[2] + r2 : acc[2] - r2;
}

/// out = M x (out must not alias x).
inline void MatrixVector(const double* m, const double* x, double* out) {
  Store2(out, (Load2(m) * x[0] + Load2(m + 3) * x[1]) + Load2(m + 6) * x[2]);
  out[2] = m[2] * x[0] + (m[5] * x[1] + m[8] * x[2]);
}

/// acc += sign M^T x (each row a column of M dotted with x, in order, as Eigen's
/// M.transpose() * x).
template <int kSign>
inline void AccumulateTransposedMatrixVector(const double* m, const double* x, double* acc) {
  const double r0 = (m[0] * x[0] + m[1] * x[1]) + m[2] * x[2];
  const double r1 = (m[3] * x[0] + m[4] * x[1]) + m[5] * x[2];
  const double r2 = (m[6] * x[0] + m[7] * x[1]) + m[8] * x[2];
  const Packet2 r01 = {r0, r1};
  Store2(acc, kSign > 0 ? Load2(acc) + r01 : Load2(acc) - r01);
  acc[2] = kSign > 0 ? acc[2] + r2 : acc[2] - r2;
}

}  // namespace virep::dlo::internal
