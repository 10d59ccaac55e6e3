#include "tests/utilities/scenes.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace virep::testing {

world::SceneObject Box(int id, const Eigen::Vector3d& size, const Eigen::Vector3d& center,
                       const std::string& group) {
  return world::SceneObject{
      id, "box " + std::to_string(id), group,
      geometry::ConvexPolyhedron::MakeBox(size, geometry::MakePose(center)).value()};
}

world::DloSpec ElasticCable(double length, double radius, double youngs_modulus, int segments) {
  world::DloSpec s;
  s.model = "elastic";
  s.length = length;
  s.radius = radius;
  s.density = 1100;
  s.youngs_modulus = youngs_modulus;
  s.poisson = 0.4;
  s.segments = segments;
  s.grasp = length;
  return s;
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

world::Scene WithFarBoxes(const world::Scene& scene, int count) {
  std::vector<world::SceneObject> objects = scene.objects();
  int next_id = 1;
  double x0 = scene.dlo().initial_gripper.translation().x();
  for (const auto& o : objects) {
    next_id = std::max(next_id, o.id + 1);
    x0 = std::max(x0, o.shape.aabb().hi.x());
  }
  x0 += 3.0;
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(std::max(count, 1)))));
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d c(x0 + 0.3 * (i % side), 0.3 * ((i / side) % side), 0.3 * (i / (side * side)));
    objects.push_back(Box(next_id + i, {0.1, 0.1, 0.1}, c));
  }
  return world::Scene::Make(scene.name(), scene.gravity(), std::move(objects), scene.dlo()).value();
}

geometry::Pose ArbitraryPose_AW() {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  return geometry::MakePose({1.3, -0.7, 0.45}, R);
}

world::Scene WithoutObject(const world::Scene& scene, int id, const std::string& name) {
  std::vector<world::SceneObject> objects;
  for (const auto& o : scene.objects()) {
    if (o.id != id) objects.push_back(o);
  }
  return world::Scene::Make(name, scene.gravity(), objects, scene.dlo()).value();
}

}  // namespace virep::testing
