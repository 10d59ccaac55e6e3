#include "common/contact/detection.h"

#include "common/base/check.h"

namespace virep::contact {

void DetectProximities(const world::Scene& scene, const std::vector<Eigen::Vector3d>& p_WN,
                       double max_distance, std::vector<Proximity>* out, std::vector<int>* candidates) {
  VIREP_THROW_UNLESS(out != nullptr && candidates != nullptr);
  VIREP_THROW_UNLESS(p_WN.size() >= 2, "DLO has " << p_WN.size() << " nodes");
  for (size_t i = 0; i < p_WN.size(); ++i) {
    VIREP_THROW_UNLESS(p_WN[i].allFinite(), "node " << i << " is not finite: ("
                                                    << p_WN[i].transpose() << ")");
  }
  const auto& objects = scene.objects();
  scene.tree().Overlapping(geometry::BoundsOf(p_WN), max_distance, candidates);
  for (size_t j = 0; j + 1 < p_WN.size(); ++j) {
    for (const int k : *candidates) {
      auto cp = geometry::SegmentToPolyhedron(p_WN[j], p_WN[j + 1], objects[k].shape, max_distance);
      if (cp) out->push_back(Proximity{static_cast<int>(k), static_cast<int>(j), *cp});
    }
  }
}

}  // namespace virep::contact
