#include "tests/utilities/paper_demo.h"

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include <Eigen/Geometry>

#include "common/io/demo_csv.h"
#include "common/teach/pipeline.h"

#ifndef VIREP_SOURCE_DIR
#define VIREP_SOURCE_DIR "."
#endif

namespace virep::testing {

namespace {

// A keyframe: RLO tip V0 position (m) and yaw psi (rad) of the horizontal RLO about +z, reached
// after `duration` seconds of constant-speed motion from the previous keyframe.
struct Key {
  Eigen::Vector3d tip;
  double yaw_deg;
  double duration;
};

constexpr double kLength = 0.20;  // RLO length; gripped at V1 (arc length 0.20).
constexpr double kRadius = 0.004;
constexpr double kPress = 0.0003;  // The operator presses 0.3 mm into a surface it touches.

geometry::Pose GripperFromTip(const Eigen::Vector3d& tip, double yaw) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  geometry::Pose X = geometry::Pose::Identity();
  X.linear() = R;
  X.translation() = tip + kLength * R.col(0);
  return X;
}

}  // namespace

teach::Demonstration MakePaperDemo(double rate) {
  const double r = kRadius, p = kPress;
  const double hole_plate_front = 0.16, left_plate_face = 0.01;
  const double post5_inner = 0.03, bar6_bottom = 0.10, block2_top = 0.05, block7_top = 0.05;
  const std::vector<Key> keys = {
      // (a) The RLO lies on the right block (E/F,7), is picked up and lifted.
      {{0.32, 0.0, block7_top + r - p}, 0, 0.0},
      {{0.32, 0.0, block7_top + r - p}, 0, 0.5},
      {{0.32, 0.0, 0.084}, 0, 0.6},
      // Turned so that it meets the plate with the hole at 20 degrees.
      {{0.32, 0.0, 0.084}, 70, 0.8},
      {{0.20, -0.09, 0.07}, 70, 0.8},
      {{0.20, -0.09, 0.07}, 70, 0.2},
      // (b) Towards the plate until the left vertex touches the front post (V/F,4).
      {{hole_plate_front + r - p, -0.09, 0.07}, 70, 1.2},
      {{hole_plate_front + r - p, -0.09, 0.07}, 70, 0.4},
      // (c) Laid down on the surface (E/F,4), lifted off: the surface is lost (N).
      {{hole_plate_front + r - p, -0.09, 0.07}, 85, 0.6},
      {{hole_plate_front + r - p, -0.09, 0.07}, 85, 0.3},
      {{hole_plate_front + r + 0.010, -0.09, 0.07}, 85, 0.4},
      {{0.26, -0.09, 0.07}, 85, 0.5},
      {{0.26, -0.09, 0.07}, 0, 0.8},
      {{0.19, 0.0, 0.07}, 0, 0.6},
      // Through the hole, then sideways until the opposite edge of the hole is found (E/F,5).
      {{0.03, 0.0, 0.07}, 0, 1.4},
      {{0.03, 0.0, 0.07}, 0, 0.2},
      {{0.03, post5_inner - r + p, 0.07}, 0, 0.8},
      {{0.03, post5_inner - r + p, 0.07}, 0, 0.3},
      // (d) To the top of the hole (E/F,5 & E/F,6).
      {{0.03, post5_inner - r + p, bar6_bottom - r + p}, 0, 0.8},
      {{0.03, post5_inner - r + p, bar6_bottom - r + p}, 0, 0.3},
      // (e) Left until the left vertex touches the left plate (V/F,1 & E/F,5 & E/F,6).
      {{left_plate_face + r - p, post5_inner - r + p, bar6_bottom - r + p}, 0, 0.6},
      {{left_plate_face + r - p, post5_inner - r + p, bar6_bottom - r + p}, 0, 0.3},
      // (f) Down until it lies on the left block: V/F,1 & E/F,5, then V/F,1 & E/F,2 & E/F,5.
      {{left_plate_face + r - p, post5_inner - r + p, block2_top + r - p}, 0, 1.2},
      {{left_plate_face + r - p, post5_inner - r + p, block2_top + r - p}, 0, 0.6},
  };

  teach::Demonstration demo;
  demo.name = "paper-fig4 (scripted)";
  const double dt = 1.0 / rate;
  double t_key = 0.0;
  long index = 0;
  for (size_t k = 1; k < keys.size(); ++k) {
    const Key& a = keys[k - 1];
    const Key& b = keys[k];
    const double t_end = t_key + b.duration;
    // Constant speed between keyframes: a hand moving onto a surface does not slow to zero
    // before touching it; the surface stops it.
    for (; index * dt < t_end - 1e-12; ++index) {
      const double t = index * dt;
      const double s = b.duration > 0 ? (t - t_key) / b.duration : 1.0;
      const Eigen::Vector3d tip = a.tip + s * (b.tip - a.tip);
      const double yaw = (a.yaw_deg + s * (b.yaw_deg - a.yaw_deg)) * M_PI / 180.0;
      demo.samples.push_back(teach::DemoSample{t, GripperFromTip(tip, yaw), true});
    }
    t_key = t_end;
  }
  demo.samples.push_back(teach::DemoSample{index * dt,
                                           GripperFromTip(keys.back().tip, keys.back().yaw_deg * M_PI / 180.0),
                                           true});
  return demo;
}

std::string SourcePath(const std::string& relative) {
  return std::string(VIREP_SOURCE_DIR) + "/" + relative;
}

const TaughtPaper& TaughtOn(const std::string& scene_file) {
  static std::mutex mu;
  static std::map<std::string, std::unique_ptr<TaughtPaper>> cache;
  std::lock_guard<std::mutex> lock(mu);
  std::unique_ptr<TaughtPaper>& p = cache[scene_file];
  if (!p) {
    p.reset(new TaughtPaper{io::ReadSceneFile(SourcePath(scene_file)).value(), {}});
    const teach::Demonstration demo = io::ReadDemoFile(SourcePath("deploy/demos/paper-fig4.csv")).value();
    p->program = teach::Analyze(p->scene.scene, p->scene.sha256, demo, {}).value().program;
  }
  return *p;
}

}  // namespace virep::testing
