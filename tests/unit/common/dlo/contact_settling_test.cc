// Hard contact cases of the elastic rod (issue 10): stiff and long cables laid onto a box,
// pressed with ten times their weight and dragged over an edge. Every frame must settle: none
// undone, no stretched segment, no force step a hand would feel as a jolt.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>

#include "common/dlo/dlo.h"
#include "tests/utilities/scenes.h"

namespace virep::dlo {
namespace {

using Eigen::Vector3d;

// 0.5 m, r = 3 mm, E = 6 GPa (a stiff cable: q L^3 / EI = 0.12), gripped at V1.
world::DloSpec StiffCable(int segments) { return testing::ElasticCable(0.5, 0.003, 6e9, segments); }

// Box id 7: top face at z = 0.05, x in [-0.3, 0.3].
world::Scene BoxScene(const world::DloSpec& dlo) {
  return world::Scene::Make("box", {0, 0, -9.81}, {testing::Box(7, {0.6, 0.3, 0.1}, {0, 0, 0})}, dlo)
      .value();
}

struct Figures {
  int frames{0}, undone{0}, unsettled{0}, first_undone{-1};
  double worst_strain{0};
  double worst_force_step{0};  // N between consecutive frames (device force)
  double final_force_z{0};
};

// Runs the device path; strain and force steps are measured on every frame.
Figures Run(const DloModel& m, const world::Scene& scene, DloState* s,
            const std::function<geometry::Pose(int)>& path, int frames) {
  Figures f;
  Vector3d last = Vector3d::Zero();
  for (int i = 0; i < frames; ++i) {
    const StepOutput out = Step(m, StepInput{path(i), true, 1e-3, &scene}, s);
    ++f.frames;
    f.undone += out.recovered;
    f.unsettled += out.contacts_unsettled;
    if (out.recovered && f.first_undone < 0) f.first_undone = i;
    for (int j = 0; j < m.num_segments(); ++j) {
      const double strain = std::abs((s->p_WN[j + 1] - s->p_WN[j]).norm() / m.segment_length() - 1);
      f.worst_strain = std::max(f.worst_strain, strain);
    }
    if (i > 0) f.worst_force_step = std::max(f.worst_force_step, (out.device.force - last).norm());
    last = out.device.force;
    f.final_force_z = out.device.force.z();
  }
  return f;
}

void Print(const char* what, const Figures& f) {
  std::printf("%s: %d frames, %d undone (first %d), %d unsettled, worst strain %.2e, worst force step %.3f N, "
              "force z %.3f N\n", what, f.frames, f.undone, f.first_undone, f.unsettled, f.worst_strain,
              f.worst_force_step, f.final_force_z);
}

// The stiff cable over the box: the gripper height at which it lies on the face, and how far
// below that the device goes to press with ten weights through the coupling.
struct OnTheBox {
  explicit OnTheBox(int segments)
      : spec(StiffCable(segments)), scene(BoxScene(spec)), model(DloModel::FromSpec(spec).value()),
        rest(0.05 + spec.radius), press(10 * model.mass() * 9.81 / model.options().coupling_stiffness) {}
  world::DloSpec spec;
  world::Scene scene;
  DloModel model;
  double rest, press;
};

// Lowered level at 1 cm/s from 2 cm above the face until it lies on it, then pressed down by
// ten weights over the coupling and held.
Figures LowerAndPress(int segments) {
  const OnTheBox box(segments);
  const double rest = box.rest, press = box.press;
  const auto z_at = [&](int i) {
    const double t = i * 1e-3;
    const double lowered = std::max(rest, rest + 0.02 - 0.01 * t);
    const double t_down = 2.0;  // lying from t = 2 s, then pressed over 1 s
    return lowered - press * std::clamp(t - t_down - 0.5, 0.0, 1.0);
  };
  DloState s = MakeInitialState(box.model, geometry::MakePose({0.25, 0, rest + 0.02}));
  return Run(box.model, box.scene, &s, [&](int i) { return geometry::MakePose({0.25, 0, z_at(i)}); }, 5000);
}

// Lying on the face and pressed with ten weights, then dragged at 5 cm/s (reached in 0.2 s, as a
// hand starts; a velocity step would jolt through the coupling's damper, 8 N s/m x 5 cm/s) until
// its free end is 10 cm past the box's edge at x = -0.3 (the cable drapes over it), then held.
Figures DragOverTheEdge(int segments) {
  const OnTheBox box(segments);
  const double rest = box.rest, press = box.press;
  const auto at = [&](int i) {
    const double t = i * 1e-3;
    const double z = rest - press * std::clamp(t / 0.5, 0.0, 1.0);
    // Travel of a 0.2 s linear velocity ramp to 5 cm/s, then constant, stopping the same way.
    const auto travel = [](double u) {
      const double a = std::clamp(u, 0.0, 0.2), b = std::clamp(u - 0.2, 0.0, 2.8), c = std::clamp(u - 3.0, 0.0, 0.2);
      return 0.05 * (a * a / 0.4 + b + (c - c * c / 0.4));
    };
    return geometry::MakePose({0.25 - travel(t - 1.0), 0, z});
  };
  DloState s = MakeInitialState(box.model, at(0));
  Figures f = Run(box.model, box.scene, &s, at, 5000);
  EXPECT_LT(s.p_WN.front().x(), -0.3) << "the free end should be past the edge";
  return f;
}

// No jolt: a force step between two frames below what a haptic device renders as a small tap
// (measured: under 0.1 N; before, jumps above 10 N).
constexpr double kMaxForceStep = 0.25;  // N

GTEST_TEST(ContactSettlingTest, StiffCableLoweredAndPressedSettlesEveryFrame) {
  for (int n : {50, 100}) {
    const Figures f = LowerAndPress(n);
    Print(n == 50 ? "stiff N=50 lowered and pressed" : "stiff N=100 lowered and pressed", f);
    EXPECT_EQ(f.undone, 0) << n;
    EXPECT_EQ(f.unsettled, 0) << n;
    EXPECT_LT(f.worst_strain, 1e-3) << n;
    EXPECT_LT(f.worst_force_step, kMaxForceStep) << n;
    // The coupling renders the ten weights the face pushes back with.
    const double weight = DloModel::FromSpec(StiffCable(n)).value().mass() * 9.81;
    EXPECT_NEAR(f.final_force_z, 10 * weight, 0.5 * weight) << n;
  }
}

GTEST_TEST(ContactSettlingTest, StiffCableDraggedOverAnEdgeSettlesEveryFrame) {
  for (int n : {50, 100}) {
    const Figures f = DragOverTheEdge(n);
    Print(n == 50 ? "stiff N=50 dragged over an edge" : "stiff N=100 dragged over an edge", f);
    EXPECT_EQ(f.undone, 0) << n;
    EXPECT_EQ(f.unsettled, 0) << n;
    EXPECT_LT(f.worst_strain, 1e-3) << n;
    EXPECT_LT(f.worst_force_step, kMaxForceStep) << n;
  }
}

}  // namespace
}  // namespace virep::dlo

namespace virep::dlo {
namespace {

// Centre of mass of the nodes (end nodes count half, as their masses).
Vector3d CentreOfMass(const std::vector<Vector3d>& p) {
  Vector3d sum = 0.5 * (p.front() + p.back());
  for (size_t i = 1; i + 1 < p.size(); ++i) sum += p[i];
  return sum / static_cast<double>(p.size() - 1);
}

// No invented drag (issue 10): a hand carrying the 0.3 m paper cable at a steady 0.5 m/s feels
// what it feels at rest (Galilean invariance; before, 0.11 N of viscous force), and the cable
// released falls g t^2 / 2 within 0.5 % after 0.4 s (its centre of mass: the internal forces of
// the unbending cable cancel; the symplectic step alone is 1 / n = 0.25 % long).
GTEST_TEST(NoDragTest, ACarriedCableFeelsOnlyItsWeightAndAReleasedOneFallsFreely) {
  const world::DloSpec spec = testing::ElasticCable(0.3, 0.004, 5e7, 20);
  const DloModel m = DloModel::FromSpec(spec).value();
  const world::Scene& empty = testing::EmptyScene();
  DloState s = MakeInitialState(m, geometry::MakePose({0, 0, 1}));
  for (int i = 0; i < 3000; ++i) Step(m, StepInput{geometry::MakePose({0, 0, 1}), true, 1e-3, &empty}, &s);
  // A twin at rest, stepped alongside (the cable still swings a little: no drag damps that).
  DloState carried = s, still = s;
  for (auto& v : carried.v) v.y() = 0.5;
  double worst = 0;
  for (int i = 1; i <= 500; ++i) {
    const StepOutput out = Step(m, StepInput{geometry::MakePose({0, 0.5 * i * 1e-3, 1}), true, 1e-3, &empty}, &carried);
    const StepOutput ref = Step(m, StepInput{geometry::MakePose({0, 0, 1}), true, 1e-3, &empty}, &still);
    worst = std::max(worst, (out.device.force - ref.device.force).norm());
  }
  std::printf("carried at 0.5 m/s: force differs from rest by %.2e N (weight %.3f N)\n", worst, m.mass() * 9.81);
  EXPECT_LT(worst, 1e-6);
  const Vector3d c0 = CentreOfMass(s.p_WN);
  const double vz0 = CentreOfMass(s.v).z();
  for (int i = 0; i < 400; ++i) Step(m, StepInput{geometry::MakePose({0, 0, 1}), false, 1e-3, &empty}, &s);
  const double t = 0.4, drop = 9.81 * t * t / 2 - vz0 * t;
  std::printf("released: centre of mass fell %.5f m in 0.4 s (expected g t^2 / 2 - v0 t = %.5f m)\n", c0.z() - CentreOfMass(s.p_WN).z(), drop);
  EXPECT_NEAR(c0.z() - CentreOfMass(s.p_WN).z(), drop, 0.005 * drop);
}

}  // namespace
}  // namespace virep::dlo

namespace virep::dlo {
namespace {

// First bending frequency (Hz) of a clamped-free cable gripped at V1 through `options`: a
// zero-gravity free vibration from a mode-1-like velocity, timed by the tip's zero crossings.
double FirstBendingFrequency(const world::DloSpec& spec, const ElasticOptions& options) {
  const DloModel m = DloModel::FromSpec(spec, options).value();
  const world::Scene space = world::Scene::Make("space", Vector3d::Zero(), {}, spec).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  for (int i = 0; i <= m.num_segments(); ++i) {
    const double u = 1.0 - static_cast<double>(i) / m.num_segments();  // 0 at the grip (V1)
    s.v[i].z() = 0.05 * u * u;
  }
  std::vector<double> crossings;
  double last = s.p_WN[0].z();
  for (int i = 0; i < 3000; ++i) {
    Step(m, StepInput{geometry::Pose::Identity(), true, 1e-3, &space}, &s);
    const double z = s.p_WN[0].z();
    if ((last < 0) != (z < 0)) crossings.push_back(s.time - 1e-3 * z / (z - last));
    last = z;
  }
  if (crossings.size() < 3) return 0.0;
  return 0.5 * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

double EulerBernoulliFirstFrequency(const world::DloSpec& s) {
  const double A = M_PI * s.radius * s.radius, I = M_PI * std::pow(s.radius, 4) / 4;
  return 1.8751 * 1.8751 / (2 * M_PI) * std::sqrt(s.youngs_modulus * I / (s.density * A * std::pow(s.length, 4)));
}

// The coupling lets the operator feel the cable (issue 10): with the device model of a 3-DOF
// force / 6-DOF pose device (no torque rendered, so the orientation follows the device
// kinematically; a 2 kN/m translational coupling and a 10 g virtual gripper), the first bending
// mode of a stiff and of a soft cable is within 5 % of Euler-Bernoulli. With the haptic defaults
// (2 N m/rad rotational coupling, 0.1 kg gripper) the stiff cable's is 38 % low.
GTEST_TEST(CouplingTest, FirstBendingModeThroughTheCouplingIsTheCablesOwn) {
  const world::DloSpec stiff = StiffCable(40), soft = testing::ElasticCable(0.3, 0.004, 5e7, 40);
  for (const world::DloSpec& spec : {stiff, soft}) {
    const ElasticOptions device = CouplingFor(HapticDevice{});
    const double f = FirstBendingFrequency(spec, device), ref = EulerBernoulliFirstFrequency(spec);
    const double f_old = FirstBendingFrequency(spec, ElasticOptions{});
    std::printf("E = %.0e Pa: first mode %.3f Hz through the device coupling, %.3f Hz with the old defaults, "
                "Euler-Bernoulli %.3f Hz\n", spec.youngs_modulus, f, f_old, ref);
    EXPECT_NEAR(f / ref, 1.0, 0.05) << spec.youngs_modulus;
  }
}

}  // namespace
}  // namespace virep::dlo
