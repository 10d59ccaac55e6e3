#include "common/world/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

namespace virep::world {

namespace {

std::string Excerpt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

bool InCell(const Eigen::Vector3d& p) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= SceneRanges::kMaxCoordinate;
}

Status CheckWorkspace(const geometry::Aabb& w, const Eigen::Vector3d& gripper) {
  if (!InCell(w.lo) || !InCell(w.hi) || !(w.lo.array() < w.hi.array()).all()) {
    return Status::InvalidArgument("workspace must have min < max, within 1000 m of the origin");
  }
  if (!((gripper.array() >= w.lo.array()).all() && (gripper.array() <= w.hi.array()).all())) {
    return Status::InvalidArgument("workspace must contain dlo.initial_gripper");
  }
  return Status::Ok();
}

geometry::Aabb DefaultWorkspace(const std::vector<SceneObject>& objects, const DloSpec& dlo) {
  geometry::Aabb box{dlo.initial_gripper.translation(), dlo.initial_gripper.translation()};
  for (const auto& o : objects) {
    box.lo = box.lo.cwiseMin(o.shape.aabb().lo);
    box.hi = box.hi.cwiseMax(o.shape.aabb().hi);
  }
  const double margin = std::max(1.0, 2.0 * dlo.length);
  box.lo.array() -= margin;
  box.hi.array() += margin;
  return box;
}

}  // namespace

Status ValidateDloSpec(const DloSpec& dlo) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (dlo.model != "rigid" && dlo.model != "elastic") {
    return Status::InvalidArgument("dlo.model must be \"rigid\" or \"elastic\", got \"" + dlo.model.substr(0, 40) +
                                   "\"");
  }
  using R = SceneRanges;
  auto within = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!within(dlo.length, R::kMinLength, R::kMaxLength)) {
    return Status::InvalidArgument("dlo.length must be in [0.001, 100] m, got " + Excerpt(dlo.length));
  }
  if (!positive(dlo.radius) || dlo.radius < R::kMinRadius || dlo.radius >= 0.5 * dlo.length) {
    return Status::InvalidArgument("dlo.radius must be >= 1e-5 m and below half the length, got " + Excerpt(dlo.radius));
  }
  if (dlo.segments < 1 || dlo.segments > 1000) {
    return Status::InvalidArgument("dlo.segments must be in [1, 1000]");
  }
  if (dlo.model == "elastic" && dlo.segments < 2) {
    return Status::InvalidArgument("dlo.segments must be >= 2 for an elastic DLO");
  }
  if (!within(dlo.density, R::kMinDensity, R::kMaxDensity)) {
    return Status::InvalidArgument("dlo.density must be in [1, 1e5] kg/m^3, got " + Excerpt(dlo.density));
  }
  if (!within(dlo.youngs_modulus, R::kMinYoungs, R::kMaxYoungs)) {
    return Status::InvalidArgument("dlo.youngs_modulus must be in [1e2, 1e13] Pa, got " + Excerpt(dlo.youngs_modulus));
  }
  if (!std::isfinite(dlo.poisson) || dlo.poisson <= -1.0 || dlo.poisson >= 0.5) {
    return Status::InvalidArgument("dlo.poisson must be in (-1, 0.5)");
  }
  if (!std::isfinite(dlo.grasp) || dlo.grasp < 0 || dlo.grasp > dlo.length) {
    return Status::InvalidArgument("dlo.grasp must be in [0, length]");
  }
  if (dlo.substeps < 0 || dlo.substeps > 10000 || dlo.iterations < 0 || dlo.iterations > 100) {
    return Status::InvalidArgument("dlo.substeps must be in [1, 10000] and dlo.iterations in [1, 100]");
  }
  if (!std::isfinite(dlo.damping) || dlo.damping > R::kMaxDamping) {
    return Status::InvalidArgument("dlo.damping must be finite and at most 1e4 1/s");
  }
  if (!dlo.solver.empty() && dlo.solver != "direct" && dlo.solver != "gauss-seidel") {
    return Status::InvalidArgument("dlo.solver must be \"direct\" or \"gauss-seidel\", got \"" +
                                   dlo.solver.substr(0, 40) + "\"");
  }
  return Status::Ok();
}

Result<Scene> Scene::Make(std::string name, Eigen::Vector3d gravity,
                          std::vector<SceneObject> objects, DloSpec dlo,
                          std::optional<geometry::Aabb> workspace) {
  if (!gravity.allFinite() || gravity.norm() > SceneRanges::kMaxGravity) {
    return Status::InvalidArgument("gravity must be finite and at most 100 m/s^2, got |g| = " + Excerpt(gravity.norm()));
  }
  std::set<int> ids;
  for (size_t i = 0; i < objects.size(); ++i) {
    const int id = objects[i].id;
    if (id <= 0) {
      return Status::InvalidArgument("objects[" + std::to_string(i) + "].id must be positive, got " +
                                     std::to_string(id));
    }
    if (!ids.insert(id).second) {
      return Status::InvalidArgument("objects[" + std::to_string(i) + "].id " + std::to_string(id) +
                                     " is a duplicate");
    }
    // Negative: the DLO model's defaults; else 0 <= dynamic <= static <= kMaxFriction.
    const double mu_s = objects[i].friction_static, mu_d = objects[i].friction_dynamic;
    const bool defaults = mu_s < 0 && mu_d < 0;
    if (!defaults && !(mu_d >= 0 && mu_d <= mu_s && mu_s <= kMaxFriction)) {
      return Status::InvalidArgument("objects[" + std::to_string(i) + "].friction must be 0 <= dynamic <= static <= 2, got " +
                                     Excerpt(mu_s) + " / " + Excerpt(mu_d));
    }
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!InCell(objects[i].shape.aabb().lo) || !InCell(objects[i].shape.aabb().hi)) {
      return Status::InvalidArgument("objects[" + std::to_string(i) + "] reaches beyond 1000 m from the origin");
    }
  }
  VIREP_RETURN_IF_ERROR(ValidateDloSpec(dlo));
  if (!dlo.initial_gripper.matrix().allFinite() || !InCell(dlo.initial_gripper.translation())) {
    return Status::InvalidArgument("dlo.initial_gripper must be finite and within 1000 m of the origin");
  }
  if (workspace) VIREP_RETURN_IF_ERROR(CheckWorkspace(*workspace, dlo.initial_gripper.translation()));

  Scene scene;
  scene.name_ = std::move(name);
  scene.gravity_ = gravity;
  scene.objects_ = std::move(objects);
  scene.dlo_ = std::move(dlo);
  if (!scene.objects_.empty()) {
    geometry::Aabb all = scene.objects_[0].shape.aabb();
    for (const auto& o : scene.objects_) {
      all.lo = all.lo.cwiseMin(o.shape.aabb().lo);
      all.hi = all.hi.cwiseMax(o.shape.aabb().hi);
    }
    scene.diagonal_ = std::max(1e-3, (all.hi - all.lo).norm());
  }
  scene.explicit_workspace_ = workspace.has_value();
  scene.workspace_ = workspace ? *workspace : DefaultWorkspace(scene.objects_, scene.dlo_);
  scene.IndexGroups();
  return scene;
}

void Scene::IndexGroups() {
  std::vector<geometry::Aabb> boxes;
  boxes.reserve(objects_.size());
  for (const auto& o : objects_) boxes.push_back(o.shape.aabb());
  tree_ = ObjectTree(std::move(boxes));
  // Faces of two parts of one group are coincident when they are opposite (n_a = -n_b) and lie
  // in one plane; where their polygons overlap the surface is internal to the group.
  const double plane_tol = 1e-7 * std::max(1.0, diagonal_);
  coincident_.assign(objects_.size(), {});
  for (size_t i = 0; i < objects_.size(); ++i) {
    coincident_[i].assign(objects_[i].shape.faces().size(), {});
  }
  for (size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].group.empty()) continue;
    for (size_t j = 0; j < objects_.size(); ++j) {
      if (i == j || objects_[j].group != objects_[i].group) continue;
      const auto& fi = objects_[i].shape.faces();
      const auto& fj = objects_[j].shape.faces();
      for (size_t a = 0; a < fi.size(); ++a) {
        for (size_t b = 0; b < fj.size(); ++b) {
          if (fi[a].normal.dot(fj[b].normal) < -1.0 + 1e-9 &&
              std::abs(fi[a].offset + fj[b].offset) < plane_tol) {
            coincident_[i][a].push_back({static_cast<int>(j), static_cast<int>(b)});
          }
        }
      }
    }
  }
}

int Scene::IndexOfId(int id) const {
  for (size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

bool Scene::IsFaceInternalAt(int object_index, int face, const Eigen::Vector3d& p_W,
                             double tolerance) const {
  for (const auto& [other, other_face] : coincident_.at(object_index).at(face)) {
    if (objects_[other].shape.FaceContainsProjection(other_face, p_W, tolerance)) return true;
  }
  return false;
}

Scene Scene::Transformed(const geometry::Pose& X_AW) const {
  Scene out = *this;
  for (auto& o : out.objects_) o.shape = o.shape.Transformed(X_AW);
  out.dlo_.initial_gripper = X_AW * dlo_.initial_gripper;
  out.gravity_ = X_AW.linear() * gravity_;
  geometry::Aabb w{Eigen::Vector3d::Constant(1e300), Eigen::Vector3d::Constant(-1e300)};
  for (int c = 0; c < 8; ++c) {  // The box around the moved box.
    const Eigen::Vector3d corner((c & 1 ? workspace_.hi : workspace_.lo).x(), (c & 2 ? workspace_.hi : workspace_.lo).y(),
                                 (c & 4 ? workspace_.hi : workspace_.lo).z());
    w.lo = w.lo.cwiseMin(X_AW * corner);
    w.hi = w.hi.cwiseMax(X_AW * corner);
  }
  out.workspace_ = w;
  out.IndexGroups();
  return out;
}

}  // namespace virep::world
