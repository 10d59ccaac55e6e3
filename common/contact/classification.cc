#include "common/contact/classification.h"

#include <algorithm>
#include <cmath>

namespace virep::contact {

namespace {

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Threshold for "keep or enter label X": relaxed by mu when the track already has X, tightened
// when it has a competitor (by 2 mu if X is the unstable side of the decision).
double Biased(double base, double mu, bool had_it, bool had_competitor, bool unstable_side) {
  if (had_it) return base + (unstable_side ? mu : 2.0 * mu);
  if (had_competitor) return base - (unstable_side ? 2.0 * mu : mu);
  return base;
}

}  // namespace

void ClassifyScratch::Reserve(const world::Scene& scene) {
  size_t faces = 0;
  for (const auto& o : scene.objects()) faces = std::max(faces, o.shape.faces().size());
  active.reserve(faces);
  covered.reserve(faces);
}

std::optional<SingleContact> Classify(const world::Scene& scene, const Proximity& proximity,
                                      const std::vector<Eigen::Vector3d>& p_WN,
                                      const dlo::DloModel& model, const ContactParams& params,
                                      const LabelHint* previous) {
  ClassifyScratch scratch;
  return Classify(scene, proximity, p_WN, model, params, previous, &scratch);
}

namespace {

// Stage 1: contact normal from the closest points; inside or touching the axis, the face of
// least penetration (contact-states.md §6.1).
Eigen::Vector3d ContactNormal(const geometry::ConvexPolyhedron& poly, const geometry::SegmentClosestPoints& cp) {
  constexpr double kTouching = 1e-12;  // m
  if (cp.distance > kTouching) return (cp.p_WX - cp.p_WY) / cp.distance;
  int f = -1;
  poly.SignedPlaneDistance(cp.p_WX, &f);
  return poly.faces()[f].normal;
}

// Stage 2: the active faces at y. Faces covered by another part of the same composed object
// are internal: at a seam (y on the boundary of the covered region) the contact belongs to the
// remaining outer face; a point covered deeper than the DLO radius cannot be touched without
// passing through the other part and is dropped; a shallow one (the DLO pressing slightly into
// the neighbouring part) still counts. Returns false when no face remains.
bool ActiveFaces(const world::Scene& scene, int object_index, const Eigen::Vector3d& p_WY, double eps_pos,
                 double radius, ClassifyScratch* scratch) {
  const geometry::ConvexPolyhedron& poly = scene.objects()[object_index].shape;
  std::vector<int>& active = scratch->active;
  std::vector<int>& covered = scratch->covered;
  active.clear();
  covered.clear();
  for (int f = 0; f < static_cast<int>(poly.faces().size()); ++f) {
    const geometry::Face& face = poly.faces()[f];
    if (face.normal.dot(p_WY) - face.offset < -eps_pos) continue;
    if (scene.HasInternalRegion(object_index, f) && scene.IsFaceInternalAt(object_index, f, p_WY, eps_pos)) {
      covered.push_back(f);
    } else {
      active.push_back(f);
    }
  }
  if (active.empty()) {
    for (int f : covered) {
      if (!scene.IsFaceInternalAt(object_index, f, p_WY, -radius)) active.push_back(f);
    }
  }
  return !active.empty();
}

// Stage 3: the obstacle feature: the face nearest in angle if within theta_n; else an edge
// whose faces are both active and whose direction is normal to n; else the vertex at y.
void ObstacleFeature(const geometry::ConvexPolyhedron& poly, const std::vector<int>& active,
                     const ContactParams& params, const LabelHint* previous, SingleContact* c) {
  const bool had_face = previous && previous->kind == FeatureKind::kFace;
  const bool had_lower = previous && previous->kind != FeatureKind::kFace;
  int best_face = active[0];
  double best_angle = 1e9;
  for (int f : active) {
    double angle = AngleBetween(c->n_W, poly.faces()[f].normal);
    // The previous face wins ties within mu, so two nearly equal faces do not alternate.
    if (had_face && previous->feature == f) angle -= params.mu;
    if (angle < best_angle) {
      best_angle = angle;
      best_face = f;
    }
  }
  if (had_face && previous->feature == best_face) best_angle += params.mu;
  const double face_threshold = Biased(params.theta_n, params.mu, had_face, had_lower, false);
  const auto is_active = [&](int f) { return std::find(active.begin(), active.end(), f) != active.end(); };
  int edge = -1;
  double best_edge_dot = 1e9;
  if (best_angle > face_threshold && active.size() >= 2) {
    for (int f : active) {
      for (int e : poly.faces()[f].edges) {
        const geometry::Edge& ed = poly.edges()[e];
        if (!is_active(ed.f[0]) || !is_active(ed.f[1])) continue;
        const double dot = std::abs(c->n_W.dot(poly.EdgeDirection(e)));
        if (dot < best_edge_dot) {
          best_edge_dot = dot;
          edge = e;
        }
      }
    }
  }
  if (best_angle <= face_threshold || active.size() == 1 || edge < 0) {
    // A single remaining face also covers seams of composed objects: the contact is reassigned
    // to the coplanar outer face, never to the seam edge.
    c->kind = FeatureKind::kFace;
    c->feature = best_face;
  } else if (best_edge_dot <= std::sin(params.theta_n)) {
    c->kind = FeatureKind::kEdge;
    c->feature = edge;
  } else {
    c->kind = FeatureKind::kVertex;
    double best = 1e9;
    for (int f : active) {
      for (int v : poly.faces()[f].vertices) {
        const double dist = (poly.vertices()[v] - c->p_WY).squaredNorm();
        if (dist < best) {
          best = dist;
          c->feature = v;
        }
      }
    }
  }
}

// Stage 4: the DLO feature: an end vertex if the contact is at a free end and the normal
// meets the end cap (the gripped end never yields V).
void DloSide(const Proximity& proximity, const std::vector<Eigen::Vector3d>& p_WN, const dlo::DloModel& model,
             const ContactParams& params, const LabelHint* previous, SingleContact* c) {
  const geometry::SegmentClosestPoints& cp = proximity.closest;
  const int last_segment = model.num_segments() - 1;
  constexpr double kEndTolerance = 1e-9;  // Segment parameter at an end.
  const double grasp_tol = model.radius();
  c->dlo = DloFeature::kE;
  Eigen::Vector3d u_out = Eigen::Vector3d::Zero();
  DloFeature end = DloFeature::kE;
  if (proximity.segment == 0 && cp.t <= kEndTolerance && model.grasp() > grasp_tol) {
    end = DloFeature::kV0;
    u_out = (p_WN[0] - p_WN[1]).normalized();
  } else if (proximity.segment == last_segment && cp.t >= 1.0 - kEndTolerance &&
             model.length() - model.grasp() > grasp_tol) {
    end = DloFeature::kV1;
    u_out = (p_WN[last_segment + 1] - p_WN[last_segment]).normalized();
  }
  if (end == DloFeature::kE) return;
  const bool had_v = previous && previous->dlo != DloFeature::kE;
  const bool had_e = previous && previous->dlo == DloFeature::kE;
  const double cap_angle = std::asin(std::clamp((-c->n_W).dot(u_out), -1.0, 1.0));
  // Keeping the previous DLO feature costs mu less than switching to the other one.
  const double threshold = params.theta_n + (had_v ? -params.mu : 0.0) + (had_e ? params.mu : 0.0);
  if (cap_angle > threshold) c->dlo = end;
}

// Stage 5: the class, with the sub-variants E/E-1 (lined up with the edge) and E/E-2, and the
// E/F line flag.
void SetClass(const geometry::ConvexPolyhedron& poly, const Eigen::Vector3d& u, const ContactParams& params,
              const LabelHint* previous, SingleContact* c) {
  const bool vertex_side = c->dlo != DloFeature::kE;
  switch (c->kind) {
    case FeatureKind::kFace:
      c->cls = vertex_side ? ContactClass::kVF : ContactClass::kEF;
      c->line = !vertex_side && std::abs(u.dot(poly.faces()[c->feature].normal)) <= std::sin(params.theta_n);
      break;
    case FeatureKind::kEdge: {
      if (vertex_side) {
        c->cls = ContactClass::kVE;
        break;
      }
      const bool had_ee1 = previous && previous->cls == ContactClass::kEE1;
      const bool had_ee2 = previous && previous->cls == ContactClass::kEE2;
      const double par = Biased(params.theta_par, params.mu, had_ee1, had_ee2, true);
      const double angle = std::acos(std::min(1.0, std::abs(u.dot(poly.EdgeDirection(c->feature)))));
      c->cls = angle <= par ? ContactClass::kEE1 : ContactClass::kEE2;
      break;
    }
    case FeatureKind::kVertex:
      c->cls = vertex_side ? ContactClass::kVV : ContactClass::kEV;
      break;
  }
}

}  // namespace

std::optional<SingleContact> Classify(const world::Scene& scene, const Proximity& proximity,
                                      const std::vector<Eigen::Vector3d>& p_WN,
                                      const dlo::DloModel& model, const ContactParams& params,
                                      const LabelHint* previous, ClassifyScratch* scratch) {
  const world::SceneObject& object = scene.objects().at(proximity.object_index);
  const geometry::SegmentClosestPoints& cp = proximity.closest;
  SingleContact c;
  c.object_index = proximity.object_index;
  c.object_id = object.id;
  c.segment = proximity.segment;
  c.p_WX = cp.p_WX;
  c.p_WY = cp.p_WY;
  c.gap = cp.distance - model.radius();
  c.arc_length = model.NodeArcLength(proximity.segment) + cp.t * model.segment_length();
  c.n_W = ContactNormal(object.shape, cp);
  const double eps_pos = params.eps_pos_rel * scene.diagonal();
  if (!ActiveFaces(scene, proximity.object_index, cp.p_WY, eps_pos, model.radius(), scratch)) return std::nullopt;
  ObstacleFeature(object.shape, scratch->active, params, previous, &c);
  DloSide(proximity, p_WN, model, params, previous, &c);
  const Eigen::Vector3d u = (p_WN[proximity.segment + 1] - p_WN[proximity.segment]).normalized();
  SetClass(object.shape, u, params, previous, &c);
  return c;
}

}  // namespace virep::contact
