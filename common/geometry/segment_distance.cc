#include "common/geometry/segment_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/base/check.h"
#include "common/geometry/internal/fcl_bridge.h"

namespace virep::geometry {

double ClosestPointsSegmentSegment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                   const Eigen::Vector3d& q0, const Eigen::Vector3d& q1,
                                   double* s_out, double* t_out) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-300;
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) {
    s = t = 0.0;
  } else if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      // Parallel segments (denom ~ 0): any s works; take s = 0 and clamp t.
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *s_out = s;
  *t_out = t;
  return (p0 + s * d1 - (q0 + t * d2)).squaredNorm();
}

namespace {

// Parameter interval of the segment inside the solid (Cyrus-Beck clipping), or false.
bool ClipInside(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const ConvexPolyhedron& poly,
                double* t0, double* t1) {
  double lo = 0.0, hi = 1.0;
  const Eigen::Vector3d d = b - a;
  for (const Face& f : poly.faces()) {
    const double sa = f.normal.dot(a) - f.offset;  // > 0: a outside this plane.
    const double sd = f.normal.dot(d);
    if (std::abs(sd) < 1e-300) {
      if (sa >= 0.0) return false;
      continue;
    }
    const double t = -sa / sd;
    if (sd > 0) {
      hi = std::min(hi, t);
    } else {
      lo = std::max(lo, t);
    }
    if (lo >= hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

// Exact closest points between the segment and the polygon of face f (segment outside).
void SegmentToFace(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const ConvexPolyhedron& poly,
                   int f, SegmentClosestPoints* best) {
  const Face& face = poly.faces()[f];
  auto consider = [&](double dist, double t, const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    // Strict improvement only: ties keep the earlier candidate (face interior before edges).
    if (dist < best->distance - 1e-13) {
      best->distance = dist;
      best->t = t;
      best->p_WX = x;
      best->p_WY = y;
    }
  };
  int ends_over_face = 0;
  for (int end = 0; end < 2; ++end) {
    const Eigen::Vector3d& p = end == 0 ? a : b;
    const double h = face.normal.dot(p) - face.offset;
    const Eigen::Vector3d q = p - h * face.normal;
    if (h >= 0.0 && poly.FaceContainsProjection(f, q, 0.0)) {
      consider(h, end, p, q);
      ++ends_over_face;
    }
  }
  // Both ends over the (convex) polygon: no point of its edges is nearer than the nearer end's
  // plane distance, so they could only tie, and ties keep the end (a cable resting on a face
  // skips its edges).
  if (ends_over_face == 2) return;
  const auto& loop = face.vertices;
  for (size_t i = 0; i < loop.size(); ++i) {
    const Eigen::Vector3d& c = poly.vertices()[loop[i]];
    const Eigen::Vector3d& d = poly.vertices()[loop[(i + 1) % loop.size()]];
    double s = 0, t = 0;
    const double d2 = ClosestPointsSegmentSegment(a, b, c, d, &s, &t);
    consider(std::sqrt(d2), s, a + s * (b - a), c + t * (d - c));
  }
}

}  // namespace

std::optional<SegmentClosestPoints> SegmentToPolyhedron(const Eigen::Vector3d& a,
                                                        const Eigen::Vector3d& b,
                                                        const ConvexPolyhedron& poly,
                                                        double max_distance, NarrowPhase mode) {
  VIREP_THROW_UNLESS(a.allFinite() && b.allFinite(), "segment [" << a.transpose() << "] - ["
                                                                 << b.transpose() << "]");
  // Broad phase: far objects cost one box test.
  Aabb box;
  box.lo = a.cwiseMin(b);
  box.hi = a.cwiseMax(b);
  if (!poly.aabb().Overlaps(box, max_distance)) return std::nullopt;

  // Separating face plane: the distance is at least min(plane distance of a, of b), so a face
  // with both ends farther than max_distance rules the pair out without GJK.
  // The closest point of the solid lies on a face whose plane some point of the segment is
  // above (the contact normal is in the normal cone there), i.e. max(sa, sb) >= 0.
  int above = 0;
  for (const Face& f : poly.faces()) {
    const double sa = f.normal.dot(a) - f.offset, sb = f.normal.dot(b) - f.offset;
    if (std::min(sa, sb) > max_distance) return std::nullopt;
    above += std::max(sa, sb) >= 0.0;
  }
  const bool any_outside = above > 0;

  SegmentClosestPoints out;
  double t0 = 0, t1 = 1;  // the whole segment is inside when no end is above any face
  if (!any_outside || ClipInside(a, b, poly, &t0, &t1)) {
    // The axis enters the solid: report the deepest of a few axis points and its face.
    double deepest = std::numeric_limits<double>::infinity();
    for (double t : {t0, 0.5 * (t0 + t1), t1, 0.25 * (3 * t0 + t1), 0.25 * (t0 + 3 * t1)}) {
      const Eigen::Vector3d x = a + t * (b - a);
      int f = -1;
      const double s = poly.SignedPlaneDistance(x, &f);
      if (s < deepest) {
        deepest = s;
        out.t = t;
        out.p_WX = x;
        out.p_WY = x - s * poly.faces()[f].normal;
      }
    }
    out.distance = deepest;
    out.penetrating = true;
    return out;
  }

  if (mode == NarrowPhase::kAuto && above <= kExactFaceLimit) {
    out.distance = std::numeric_limits<double>::infinity();
    for (int f = 0; f < static_cast<int>(poly.faces().size()); ++f) {
      const Face& face = poly.faces()[f];
      if (std::max(face.normal.dot(a), face.normal.dot(b)) - face.offset >= 0.0) {
        SegmentToFace(a, b, poly, f, &out);
      }
    }
    if (out.distance > max_distance) return std::nullopt;
    return out;
  }

  // Narrow phase: GJK (FCL/libccd) locates the neighbourhood of the closest point.
  const internal::FclDistance approx = poly.fcl().SegmentDistance(a, b);
  // FCL over-estimates clearance by at most ~2e-5 m at tolerance 1e-9.
  constexpr double kFclSlack = 1e-4;
  if (!approx.failed && approx.distance > max_distance + kFclSlack) return std::nullopt;

  // Exact refinement on the faces whose plane passes near FCL's point; if FCL failed or the
  // refinement finds nothing consistent with FCL, search every face.
  out.distance = std::numeric_limits<double>::infinity();
  if (!approx.failed) {
    for (int f = 0; f < static_cast<int>(poly.faces().size()); ++f) {
      const Face& face = poly.faces()[f];
      if (face.normal.dot(approx.p_polyhedron) - face.offset >= -kFclSlack) {
        SegmentToFace(a, b, poly, f, &out);
      }
    }
  }
  if (approx.failed || out.distance > approx.distance + 1e-7) {
    out.distance = std::numeric_limits<double>::infinity();
    out.fcl_failed = approx.failed;
    for (int f = 0; f < static_cast<int>(poly.faces().size()); ++f) SegmentToFace(a, b, poly, f, &out);
  }
  if (out.distance > max_distance) return std::nullopt;
  return out;
}

// The point query follows SegmentToPolyhedron's branches with b = a, computing once what the
// segment computes for both ends; a + 0 keeps that code's a + t (b - a) (it turns -0 into +0).
std::optional<SegmentClosestPoints> PointToPolyhedron(const Eigen::Vector3d& p, const ConvexPolyhedron& poly,
                                                      double max_distance, NarrowPhase mode) {
  VIREP_THROW_UNLESS(p.allFinite(), "point [" << p.transpose() << "]");
  Aabb box;
  box.lo = box.hi = p;
  if (!poly.aabb().Overlaps(box, max_distance)) return std::nullopt;
  int above = 0;
  for (const Face& f : poly.faces()) {
    const double sp = f.normal.dot(p) - f.offset;
    if (sp > max_distance) return std::nullopt;
    above += sp >= 0.0;
  }
  if (mode != NarrowPhase::kAuto || above > kExactFaceLimit) return SegmentToPolyhedron(p, p, poly, max_distance, mode);
  const Eigen::Vector3d x = p + Eigen::Vector3d::Zero();
  SegmentClosestPoints out;
  if (above == 0) {  // Inside every face plane.
    int f = -1;
    const double s = poly.SignedPlaneDistance(x, &f);
    out.p_WX = x;
    out.p_WY = x - s * poly.faces()[f].normal;
    out.distance = s;
    out.penetrating = true;
    return out;
  }
  out.distance = std::numeric_limits<double>::infinity();
  auto consider = [&](double dist, const Eigen::Vector3d& on_segment, const Eigen::Vector3d& y) {
    if (dist < out.distance - 1e-13) {
      out.distance = dist;
      out.p_WX = on_segment;
      out.p_WY = y;
    }
  };
  for (int f = 0; f < static_cast<int>(poly.faces().size()); ++f) {
    const Face& face = poly.faces()[f];
    const double h = face.normal.dot(p) - face.offset;
    if (h < 0.0) continue;
    const Eigen::Vector3d q = p - h * face.normal;
    if (poly.FaceContainsProjection(f, q, 0.0)) {
      consider(h, p, q);
      continue;
    }
    const auto& loop = face.vertices;
    for (size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector3d& c = poly.vertices()[loop[i]];
      const Eigen::Vector3d& d = poly.vertices()[loop[(i + 1) % loop.size()]];
      const Eigen::Vector3d e = d - c;
      const double ee = e.squaredNorm();
      const double t = ee <= 1e-300 ? 0.0 : std::clamp(e.dot(p - c) / ee, 0.0, 1.0);
      const Eigen::Vector3d y = c + t * e;
      consider(std::sqrt((x - y).squaredNorm()), x, y);
    }
  }
  if (out.distance > max_distance) return std::nullopt;
  return out;
}

}  // namespace virep::geometry
