#include "tests/utilities/scenes.h"

#include <Eigen/Geometry>

namespace virep::testing {

world::SceneObject Box(int id, const Eigen::Vector3d& size, const Eigen::Vector3d& center,
                       const std::string& group) {
  return world::SceneObject{
      id, "box " + std::to_string(id), group,
      geometry::ConvexPolyhedron::MakeBox(size, geometry::MakePose(center)).value()};
}

world::Scene MakeScene(std::vector<world::SceneObject> objects, double length, double radius,
                       int segments) {
  world::DloSpec dlo;
  dlo.model = "rigid";
  dlo.length = length;
  dlo.radius = radius;
  dlo.segments = segments;
  dlo.grasp = length;
  return world::Scene::Make("test", {0, 0, -9.81}, std::move(objects), dlo).value();
}

const world::Scene& EmptyScene() {
  static const world::Scene scene = MakeScene({});
  return scene;
}

geometry::Pose ArbitraryPose_AW() {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  return geometry::MakePose({1.3, -0.7, 0.45}, R);
}

}  // namespace virep::testing
