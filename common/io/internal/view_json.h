// What the 3D view reads of a scene and of a frame, rounded for a screen (review_json.cc and
// scene_view_json.cc; the live station sends the same shapes).
#pragma once

#include <string>

#include <Eigen/Core>

#include "common/io/internal/json_util.h"
#include "common/world/scene.h"

namespace virep::io::internal {

inline constexpr double kViewLength = 1e-5;    ///< m: 0.01 mm
inline constexpr double kViewForce = 1e-4;     ///< N: 0.1 mN
inline constexpr double kViewUnitless = 1e-6;  ///< quaternions, normals, seconds

double ViewRound(double x, double unit);
Json ViewVector(const Eigen::Vector3d& v, double unit);
Json ViewPose(const geometry::Pose& X);
/// {name, sha256, objects: [{id, name, group, vertices, faces}], workspace, dlo}.
Json SceneViewJson(const world::Scene& scene, const std::string& sha256);

}  // namespace virep::io::internal
