// The review document of a demonstration ("virep-review/1"): the scene's geometry, the view
// frames, the force plot and the analysis, as the 3D view reads it (client/viewer).
#pragma once

#include <string>

#include "common/teach/review.h"
#include "common/world/scene.h"

namespace virep::io {

struct ReviewSource {
  std::string scene_sha256;
  std::string demo;  ///< File name or archive id, shown as the title.
};

/// One-line JSON. Lengths are rounded to 0.01 mm, forces to 0.1 mN, quaternions to 1e-6 (a
/// view needs no more; the analysis inside keeps its own precision).
std::string ReviewToJson(const world::Scene& scene, const teach::Review& review, const ReviewSource& source);

}  // namespace virep::io
