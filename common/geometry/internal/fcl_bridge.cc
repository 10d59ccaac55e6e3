#include "common/geometry/internal/fcl_bridge.h"

#include <exception>
#include <vector>

#include <fcl/narrowphase/distance.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/convex.h>

#include "common/geometry/convex_polyhedron.h"

namespace virep::geometry::internal {

namespace {
// The segment is queried as a capsule of this radius; callers subtract nothing (1 nm is far
// below every tolerance we use) but a strictly positive radius keeps libccd's support
// function well defined.
constexpr double kCoreRadius = 1e-9;
}  // namespace

struct FclConvex::Impl {
  std::shared_ptr<fcl::Convexd> convex;
};

FclConvex::FclConvex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FclConvex::~FclConvex() = default;

Result<std::shared_ptr<const FclConvex>> FclConvex::Make(const ConvexPolyhedron& poly) {
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& v : poly.vertices()) verts->push_back(v);
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& f : poly.faces()) {
    faces->push_back(static_cast<int>(f.vertices.size()));
    faces->insert(faces->end(), f.vertices.begin(), f.vertices.end());
  }
  auto impl = std::make_unique<Impl>();
  try {
    impl->convex = std::make_shared<fcl::Convexd>(verts, static_cast<int>(poly.faces().size()),
                                                  faces, /*throw_if_invalid=*/true);
  } catch (const std::exception& e) {
    return Status::InvalidArgument(std::string("FCL rejected the polyhedron: ") + e.what());
  }
  return std::shared_ptr<const FclConvex>(new FclConvex(std::move(impl)));
}

FclDistance FclConvex::SegmentDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  FclDistance out;
  const Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  fcl::Transform3d X_WS = fcl::Transform3d::Identity();
  X_WS.translation() = 0.5 * (a + b);
  if (length > 0) {
    X_WS.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / length)
                        .toRotationMatrix();
  }
  fcl::Capsuled capsule(kCoreRadius, length);
  fcl::DistanceRequestd request(/*enable_nearest_points=*/true, /*signed=*/false,
                                /*rel_err=*/0.0, /*abs_err=*/0.0, /*distance_tolerance=*/1e-9,
                                fcl::GST_LIBCCD);
  fcl::DistanceResultd result;
  result.clear();
  try {
    fcl::distance(&capsule, X_WS, impl_->convex.get(), fcl::Transform3d::Identity(), request,
                  result);
  } catch (const std::exception&) {
    // Known FCL failure modes (e.g. EPA edge validation) must never escape internal/.
    out.failed = true;
    return out;
  }
  out.distance = std::max(0.0, result.min_distance);
  out.p_segment = result.nearest_points[0];
  out.p_polyhedron = result.nearest_points[1];
  return out;
}

}  // namespace virep::geometry::internal
