#include "common/io/review_json.h"

#include <cmath>

#include "common/io/internal/view_json.h"

namespace virep::io {

using internal::Json;
using internal::kViewForce;
using internal::kViewLength;
using internal::kViewUnitless;
using internal::ViewPose;
using internal::ViewRound;
using internal::ViewVector;

namespace {

Json FrameJson(const teach::ViewFrame& f) {
  Json nodes = Json::array(), contacts = Json::array();
  for (const auto& p : f.nodes) nodes.push_back(ViewVector(p, kViewLength));
  for (const auto& c : f.contacts) {
    contacts.push_back({{"p", ViewVector(c.p_W, kViewLength)},
                        {"n", ViewVector(c.n_W, kViewUnitless)},
                        {"class", contact::ClassName(c.cls)},
                        {"object", c.object_id}});
  }
  return {{"sample", f.index}, {"t", ViewRound(f.t, kViewUnitless)}, {"nodes", nodes}, {"gripper", ViewPose(f.X_WG)},
          {"device", ViewPose(f.X_WD)}, {"force", ViewVector(f.force, kViewForce)}, {"contacts", contacts},
          {"state", f.state}};
}

}  // namespace

std::string ReviewToJson(const world::Scene& scene, const teach::Review& review, const ReviewSource& source) {
  Json frames = Json::array(), force = Json::array();
  for (const auto& f : review.frames) frames.push_back(FrameJson(f));
  for (size_t i = 0; i < review.force_t.size(); ++i) {
    force.push_back(Json::array({ViewRound(review.force_t[i], kViewUnitless), ViewRound(review.force_norm[i], kViewForce)}));
  }
  const Json j = {{"format", "virep-review/1"},
                  {"demo", source.demo},
                  {"scene", internal::SceneViewJson(scene, source.scene_sha256)},
                  {"frame_period", review.frame_period},
                  {"frames", frames},
                  {"force", force},
                  {"analysis", internal::AnalysisJson(review.analysis, true)}};
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace virep::io
