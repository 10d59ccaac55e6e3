// Small inline scenes for unit tests.
#pragma once

#include <string>
#include <vector>

#include "common/world/scene.h"

namespace virep::testing {

/// A box object.
world::SceneObject Box(int id, const Eigen::Vector3d& size, const Eigen::Vector3d& center,
                       const std::string& group = "");

/// A scene of the given objects and a rigid DLO (length, radius, grasp at V1).
world::Scene MakeScene(std::vector<world::SceneObject> objects, double length = 0.06,
                       double radius = 0.002, int segments = 1);

/// An elastic cable gripped at V1 (grasp = length), density 1100 kg/m^3 (the paper's material
/// unless E says otherwise), Poisson 0.4.
world::DloSpec ElasticCable(double length, double radius, double youngs_modulus, int segments);

/// A scene with no objects and standard gravity (0, 0, -9.81), for DLO steps in free space.
const world::Scene& EmptyScene();

/// `scene` plus `count` 10 cm boxes on a grid 0.3 m apart, starting 3 m beyond the scene's
/// objects in +x (far from anything the DLO reaches); ids after the scene's.
world::Scene WithFarBoxes(const world::Scene& scene, int count);

/// `scene` with object `id` removed (a transition that cannot happen), named `name`.
world::Scene WithoutObject(const world::Scene& scene, int id, const std::string& name);

/// A deliberately non-trivial pose for "rotated and off-origin copies".
geometry::Pose ArbitraryPose_AW();

}  // namespace virep::testing
