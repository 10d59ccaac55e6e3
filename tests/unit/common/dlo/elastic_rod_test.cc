// The elastic rod against analytic solutions (dlo-and-haptics.md §4). Each test states the
// physical expectation and its reference; printed figures go into the issue notes.
#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "common/contact/selection.h"
#include "common/dlo/dlo.h"
#include "tests/utilities/scenes.h"

namespace virep::dlo {
namespace {

using Eigen::Vector3d;

world::DloSpec Steel(int segments) {
  world::DloSpec s;
  s.model = "elastic";
  s.length = 1.0;
  s.radius = 0.005;
  s.density = 7850;
  s.youngs_modulus = 2e11;
  s.poisson = 0.3;
  s.segments = segments;
  s.grasp = 0.0;  // Clamped at V0.
  return s;
}

// Soft cable of dlo-and-haptics.md T2: L = 0.5 m, r = 4 mm, E = 1e8 Pa, q L^3 / EI = 4.6.
world::DloSpec SoftCable(int segments) {
  world::DloSpec s = Steel(segments);
  s.length = 0.5;
  s.radius = 0.004;
  s.youngs_modulus = 1e8;
  s.poisson = 0.45;
  const double EI = s.youngs_modulus * M_PI * std::pow(s.radius, 4) / 4;
  s.density = 4.6 * EI / std::pow(s.length, 3) / (M_PI * s.radius * s.radius * 9.81);
  return s;
}

// A kinematic clamp at the default solver (direct, 1 substep x 1 Newton step) unless told.
ElasticOptions Clamped(int substeps = 1, double damping = 20.0,
                       RodSolver solver = RodSolver::kDirect) {
  ElasticOptions o;
  o.coupling = false;
  o.solver = solver;
  o.substeps = substeps;
  o.damping = damping;
  return o;
}

StepOutput RunFor(const DloModel& m, DloState* s, const std::function<geometry::Pose(double)>& X_WG,
               double seconds, const world::Scene* scene = &testing::EmptyScene()) {
  StepOutput out;
  for (int i = 0; i < static_cast<int>(std::lround(seconds * 1000)); ++i) {
    out = Step(m, StepInput{X_WG(s->time + 1e-3), true, 1e-3, scene}, s);
  }
  return out;
}
StepOutput Settle(const DloModel& m, DloState* s, double seconds) {
  return RunFor(m, s, [](double) { return geometry::Pose::Identity(); }, seconds);
}

double EulerBernoulliTip(const world::DloSpec& s) {
  const double A = M_PI * s.radius * s.radius, I = M_PI * std::pow(s.radius, 4) / 4;
  return s.density * A * 9.81 * std::pow(s.length, 4) / (8 * s.youngs_modulus * I);
}

// T1: small deflection against Euler-Bernoulli, error falling with N, at the default budget
// (the direct solve's stiffness does not depend on it). The target: within 2% at N = 50.
GTEST_TEST(ElasticRodTest, CantileverMatchesEulerBernoulliAndConvergesInN) {
  const double reference = EulerBernoulliTip(Steel(20));
  EXPECT_NEAR(reference, 0.00770, 0.00002);  // dlo-and-haptics.md T1.
  double previous = 1e9;
  for (int n : {5, 10, 20, 50}) {
    const DloModel m = DloModel::FromSpec(Steel(n), Clamped()).value();
    DloState s = MakeInitialState(m, geometry::Pose::Identity());
    Settle(m, &s, 0.8);
    const double error = std::abs(-s.p_WN.back().z() / reference - 1.0);
    std::printf("T1 cantilever N=%d: tip %.5f m vs Euler-Bernoulli %.5f m, error %.2f%%\n", n,
                -s.p_WN.back().z(), reference, 100 * error);
    EXPECT_LT(error, previous);
    previous = error;
  }
  EXPECT_LT(previous, 0.02);
}

// The baseline solver: Gauss-Seidel XPBD reaches the same static shape only with a budget
// growing like N^2 (dlo-and-haptics.md §2.4b): at N = 10 with 100 substeps it matches the
// direct solve; at N = 50 with the 20 substeps that cost as much as 5 direct frames it is far
// too soft. This is why the direct solver is the default.
GTEST_TEST(ElasticRodTest, GaussSeidelNeedsABudgetGrowingWithN) {
  auto tip = [](int n, const ElasticOptions& o) {
    const DloModel m = DloModel::FromSpec(Steel(n), o).value();
    DloState s = MakeInitialState(m, geometry::Pose::Identity());
    Settle(m, &s, 0.8);
    return -s.p_WN.back().z();
  };
  const double direct10 = tip(10, Clamped()), gs10 = tip(10, Clamped(100, 20.0, RodSolver::kGaussSeidel));
  const double direct50 = tip(50, Clamped()), gs50 = tip(50, Clamped(20, 20.0, RodSolver::kGaussSeidel));
  std::printf("Gauss-Seidel vs direct tip: N=10 (100 substeps) %.5f vs %.5f m; N=50 (20 substeps) %.5f vs %.5f m\n",
              gs10, direct10, gs50, direct50);
  EXPECT_NEAR(gs10 / direct10, 1.0, 0.01);
  EXPECT_GT(gs50 / direct50, 1.2);
}

// Elastica of a cantilever under its own weight, by shooting on theta'(0):
// EI theta'' = -q (L - s) cos(theta), theta(0) = 0, theta'(L) = 0; returns (x, drop) of the tip.
std::pair<double, double> Elastica(const world::DloSpec& sp) {
  const double EI = sp.youngs_modulus * M_PI * std::pow(sp.radius, 4) / 4;
  const double q = sp.density * M_PI * sp.radius * sp.radius * 9.81, L = sp.length;
  auto shoot = [&](double k0, double* x, double* z) {
    const int steps = 4000;
    const double ds = L / steps;
    double th = 0, k = k0;
    *x = *z = 0;
    for (int i = 0; i < steps; ++i) {
      const double s = i * ds;
      auto f = [&](double ss, double t) { return -q / EI * (L - ss) * std::cos(t); };
      // RK4 on (theta, kappa); x, z by the midpoint rule.
      const double k1t = k, k1k = f(s, th);
      const double k2t = k + 0.5 * ds * k1k, k2k = f(s + 0.5 * ds, th + 0.5 * ds * k1t);
      const double k3t = k + 0.5 * ds * k2k, k3k = f(s + 0.5 * ds, th + 0.5 * ds * k2t);
      const double k4t = k + ds * k3k, k4k = f(s + ds, th + ds * k3t);
      const double th_mid = th + 0.5 * ds * k1t;
      *x += ds * std::cos(th_mid);
      *z += ds * std::sin(th_mid);
      th += ds / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
      k += ds / 6 * (k1k + 2 * k2k + 2 * k3k + k4k);
    }
    return k;  // theta'(L)
  };
  double lo = 0, hi = 100.0, x = 0, z = 0;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (shoot(mid, &x, &z) > 0 ? hi : lo) = mid;
  }
  shoot(0.5 * (lo + hi), &x, &z);
  return {x, z};
}

// T2: large deflection against the elastica, converging in N.
GTEST_TEST(ElasticRodTest, LargeDeflectionMatchesTheElastica) {
  const auto [x_ref, drop_ref] = Elastica(SoftCable(30));
  EXPECT_NEAR(drop_ref, 0.2346, 0.003);  // dlo-and-haptics.md T2 reference.
  EXPECT_NEAR(x_ref, 0.4321, 0.003);
  double previous = 1e9;
  for (int n : {10, 20, 50}) {
    const DloModel m = DloModel::FromSpec(SoftCable(n), Clamped(1, 10.0)).value();
    DloState s = MakeInitialState(m, geometry::Pose::Identity());
    Settle(m, &s, 3.0);
    const double drop = -s.p_WN.back().z(), x = s.p_WN.back().x();
    const double error = std::max(std::abs(drop / drop_ref - 1), std::abs(x / x_ref - 1));
    std::printf("T2 elastica N=%d: drop %.4f (ref %.4f), x %.4f (ref %.4f), error %.2f%%\n", n, drop,
                drop_ref, x, x_ref, 100 * error);
    EXPECT_LT(error, previous + 0.005);
    previous = error;
  }
  EXPECT_LT(previous, 0.05);
}

// T3: both ends held 0.8 m apart (test-only second clamp), inextensible, almost no bending:
// the catenary y = a cosh(x / a), 2 a sinh(D / 2a) = L.
GTEST_TEST(ElasticRodTest, HangingCableIsACatenary) {
  world::DloSpec sp = Steel(50);
  sp.youngs_modulus = 1e4;
  sp.density = 1000;
  sp.radius = 0.004;
  ElasticOptions o = Clamped(1, 5.0);
  o.inextensible = true;
  o.pinned_nodes = {50};
  const DloModel m = DloModel::FromSpec(sp, o).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  // Start from a shallow V of the right length so that the far end can sit at x = 0.8.
  for (int i = 0; i <= 50; ++i) {
    const double u = i / 50.0;
    s.p_WN[i] = Vector3d(0.8 * u, 0, -0.3 * (1 - std::abs(2 * u - 1)));
  }
  s.pinned_at[50] = Vector3d(0.8, 0, 0);
  // The frames still point along x: far from the constraints, the solver must still settle.
  Settle(m, &s, 4.0);
  double lo = 0.01, hi = 10;
  for (int it = 0; it < 100; ++it) {
    const double a = 0.5 * (lo + hi);
    (2 * a * std::sinh(0.4 / a) > 1.0 ? lo : hi) = a;
  }
  const double a = 0.5 * (lo + hi);
  const double sag_ref = a * std::cosh(0.4 / a) - a;
  const double sag = -s.p_WN[25].z();
  std::printf("T3 catenary: mid sag %.4f m vs %.4f m\n", sag, sag_ref);
  EXPECT_NEAR(sag / sag_ref, 1.0, 0.02);
  EXPECT_NEAR(sag_ref, 0.2654, 0.001);
}

// Energy of the rod: kinetic (translation and rigid-segment rotation), gravity, elastic.
double Energy(const DloModel& m, const DloState& s) {
  const int n = m.num_segments();
  const double l = m.segment_length(), r = m.radius();
  const double A = M_PI * r * r, I = M_PI * r * r * r * r / 4, J = 2 * I;
  const double me = m.density() * A * l;
  double e = 0;
  for (int i = 0; i <= n; ++i) {
    const double mi = (i == 0 || i == n) ? 0.5 * me : me;
    e += 0.5 * mi * s.v[i].squaredNorm() + mi * 9.81 * s.p_WN[i].z();
  }
  for (int j = 0; j < n; ++j) e += 0.5 * me * (r * r / 4 + l * l / 12) * s.omega[j].squaredNorm();
  for (int j = 0; j < n; ++j) {
    const Eigen::Quaterniond& q = s.q[j];
    const Vector3d d3(2 * (q.x() * q.z() + q.w() * q.y()), 2 * (q.y() * q.z() - q.w() * q.x()),
                      q.w() * q.w() - q.x() * q.x() - q.y() * q.y() + q.z() * q.z());
    e += 0.5 * m.youngs_modulus() * A * l * ((s.p_WN[j + 1] - s.p_WN[j]) / l - d3).squaredNorm();
  }
  for (int j = 0; j + 1 < n; ++j) {
    Vector3d C = (s.q[j].conjugate() * s.q[j + 1]).vec();
    e += 0.5 * (4 * m.youngs_modulus() * I / l) * (C.x() * C.x() + C.y() * C.y()) +
         0.5 * (4 * m.shear_modulus() * J / l) * C.z() * C.z();
  }
  return e;
}

// T4: an undamped cable released horizontally never gains energy.
GTEST_TEST(ElasticRodTest, EnergyNeverGrowsWithoutDamping) {
  world::DloSpec sp = SoftCable(20);
  sp.youngs_modulus = 1e7;
  const DloModel m = DloModel::FromSpec(sp, Clamped(1, 0.0)).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  const double e0 = Energy(m, s);
  const double scale = m.mass() * 9.81 * sp.length / 2;
  double worst = -1e9;
  for (int k = 0; k < 8; ++k) {
    Settle(m, &s, 0.25);
    worst = std::max(worst, Energy(m, s) - e0);
  }
  std::printf("T4 energy: worst gain %.3g J (m g L / 2 = %.3g J)\n", worst, scale);
  EXPECT_LE(worst, 0.01 * scale);
}

// T5: the cable does not stretch when the gripper moves at 1 m/s.
GTEST_TEST(ElasticRodTest, InextensibleUnderFastGripperMotion) {
  world::DloSpec sp;
  sp.model = "elastic";
  sp.length = 0.4;
  sp.radius = 0.004;
  sp.density = 1100;
  sp.youngs_modulus = 5e7;
  sp.segments = 20;
  sp.grasp = 0.4;
  ElasticOptions o = Clamped(1, 2.0);
  o.inextensible = true;
  const DloModel m = DloModel::FromSpec(sp, o).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  double worst = 0;
  for (int i = 0; i < 600; ++i) {
    // A hand sweeping sideways from rest at up to 1 m/s: y = 0.05 (1 - cos(20 t)).
    const double t = (i + 1) * 1e-3;
    const double y = 0.05 * (1.0 - std::cos(20.0 * t));
    Step(m, StepInput{geometry::MakePose({0, y, 0}), true, 1e-3, &testing::EmptyScene()}, &s);
    for (int j = 0; j < 20; ++j) {
      worst = std::max(worst, std::abs((s.p_WN[j + 1] - s.p_WN[j]).norm() / m.segment_length() - 1));
    }
  }
  std::printf("T5 max strain at 1 m/s: %.2e\n", worst);
  EXPECT_LT(worst, 1e-3);
}

// T6: at rest the clamp wrench balances the weight and its moment about the clamp (0.1%).
GTEST_TEST(ElasticRodTest, ClampWrenchBalancesWeightAndMoment) {
  const DloModel m = DloModel::FromSpec(Steel(20), Clamped()).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  const StepOutput out = Settle(m, &s, 2.0);
  const int n = 20;
  const double me = m.mass() / n;
  Vector3d weight = Vector3d::Zero(), moment = Vector3d::Zero();
  for (int i = 0; i <= n; ++i) {  // The whole DLO, the grasped node 0 too (issue 10).
    const double mi = (i == 0 || i == n) ? 0.5 * me : me;
    weight += mi * Vector3d(0, 0, -9.81);
    moment += (s.p_WN[i] - s.p_WN[0]).cross(mi * Vector3d(0, 0, -9.81));
  }
  std::printf("T6 clamp: force %.5f N vs weight %.5f N; torque %.5f vs %.5f N m\n", out.clamp.force.z(),
              weight.z(), out.clamp.torque.y(), moment.y());
  EXPECT_NEAR(out.clamp.force.z() / weight.z(), 1.0, 1e-3);
  EXPECT_NEAR(out.clamp.torque.y() / moment.y(), 1.0, 1e-3);
  EXPECT_LT(out.clamp.force.head<2>().norm(), 1e-3 * weight.norm());
}

// A cable gripped in its middle (the gripper's constraints sit inside the chain, not at an end):
// at rest both halves hang symmetrically, the clamp carries the whole weight, and the moments of
// the halves cancel; the coupled gripper sits below the device by the weight over K.
GTEST_TEST(ElasticRodTest, GrippedInTheMiddleBothHalvesHangSymmetrically) {
  for (RodSolver solver : {RodSolver::kDirect, RodSolver::kGaussSeidel}) {
    SCOPED_TRACE(solver == RodSolver::kDirect ? "direct" : "gauss-seidel");
    world::DloSpec sp = SoftCable(20);
    sp.grasp = sp.length / 2;
    ElasticOptions o;
    o.solver = solver;
    o.substeps = solver == RodSolver::kDirect ? 1 : 60;
    o.damping = 20.0;
    const DloModel m = DloModel::FromSpec(sp, o).value();
    ASSERT_EQ(m.grasp_node(), 10);
    DloState s = MakeInitialState(m, geometry::Pose::Identity());
    const StepOutput out = Settle(m, &s, 2.0);
    for (int i = 0; i < 10; ++i) {
      EXPECT_NEAR(s.p_WN[i].z(), s.p_WN[20 - i].z(), 1e-5) << "node " << i;
      EXPECT_NEAR(s.p_WN[i].x() - s.p_WN[10].x(), s.p_WN[10].x() - s.p_WN[20 - i].x(), 1e-5);
    }
    EXPECT_LT(s.p_WN[0].z(), s.p_WN[10].z() - 0.01);  // the halves droop
    // The whole rod's weight (the grasped node's too) is carried by the gripper.
    const double weight = m.mass() * 9.81;
    std::printf("mid grip: clamp force %.5f N vs weight %.5f N, torque %.2e N m, gripper %.3f mm low\n",
                -out.clamp.force.z(), weight, out.clamp.torque.norm(), -1e3 * s.p_WN[10].z());
    EXPECT_NEAR(-out.clamp.force.z() / weight, 1.0, 1e-3);
    EXPECT_LT(out.clamp.torque.norm(), 1e-3 * weight * sp.length);
    EXPECT_NEAR(-s.p_WN[10].z(), weight / o.coupling_stiffness, 0.1 * weight / o.coupling_stiffness);
  }
}

// T7: the static shape does not depend on the solver budget (substeps and Newton steps).
GTEST_TEST(ElasticRodTest, StaticShapeIndependentOfSubsteps) {
  std::vector<double> tips;
  for (auto [sub, it] : {std::pair{1, 1}, std::pair{2, 1}, std::pair{4, 1}, std::pair{1, 2}}) {
    ElasticOptions o = Clamped(sub);
    o.iterations = it;
    const DloModel m = DloModel::FromSpec(Steel(20), o).value();
    DloState s = MakeInitialState(m, geometry::Pose::Identity());
    Settle(m, &s, 0.8);
    tips.push_back(s.p_WN.back().z());
  }
  std::printf("T7 tip at 1/2/4 substeps and 2 Newton steps (N = 20): %.6f %.6f %.6f %.6f m\n",
              tips[0], tips[1], tips[2], tips[3]);
  for (size_t i = 1; i < tips.size(); ++i) EXPECT_NEAR(tips[i] / tips[0], 1.0, 0.01);
}

// T8: twisting one end by phi with the other end's frame held gives the torque G J phi / L.
GTEST_TEST(ElasticRodTest, TwistTorqueIsGJPhiOverL) {
  world::DloSpec sp = SoftCable(20);
  ElasticOptions o = Clamped(1, 20.0);
  o.pinned_nodes = {20};
  o.pinned_frames = {19};
  const DloModel m = DloModel::FromSpec(sp, o).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  const double phi = 0.5;
  // Gravity off: the scene-less step uses -9.81; hold the rod straight by pinning both ends,
  // and twist about the rod axis (+x).
  const geometry::Pose twisted =
      geometry::MakePose(Vector3d::Zero(), Eigen::AngleAxisd(phi, Vector3d::UnitX()).toRotationMatrix());
  const StepOutput out = RunFor(m, &s, [&](double) { return twisted; }, 2.0);
  const double J = M_PI * std::pow(sp.radius, 4) / 2;
  const double expected = m.shear_modulus() * J * phi / sp.length;
  // The DLO resists the twist: its torque on the gripper is about -x.
  std::printf("T8 twist torque %.5f N m vs G J phi / L = %.5f N m\n", -out.clamp.torque.x(), expected);
  EXPECT_NEAR(-out.clamp.torque.x() / expected, 1.0, 0.05);
}

// T9: the frame-averaged coupling force does not depend on the substep count.
GTEST_TEST(ElasticRodTest, FrameAveragedForceIndependentOfSubsteps) {
  world::DloSpec sp = SoftCable(20);
  sp.grasp = sp.length;
  std::vector<Vector3d> mean;
  for (int sub : {1, 4}) {
    ElasticOptions o;
    o.substeps = sub;
    const DloModel m = DloModel::FromSpec(sp, o).value();
    DloState s = MakeInitialState(m, geometry::Pose::Identity());
    Vector3d sum = Vector3d::Zero();
    for (int i = 0; i < 600; ++i) {
      const double t = (i + 1) * 1e-3;
      const StepOutput out = Step(m, StepInput{geometry::MakePose({0, 0.2 * std::sin(10 * t), 0}), true, 1e-3, &testing::EmptyScene()}, &s);
      if (i >= 300) sum += out.device.force;
    }
    mean.push_back(sum / 300);
  }
  std::printf("T9 mean device force: [%.4f %.4f %.4f] vs [%.4f %.4f %.4f] N\n", mean[0].x(), mean[0].y(),
              mean[0].z(), mean[1].x(), mean[1].y(), mean[1].z());
  EXPECT_LT((mean[0] - mean[1]).norm(), 0.05 * mean[1].norm());
}

GTEST_TEST(ElasticRodTest, NonFiniteInputNeverReachesTheState) {
  world::DloSpec sp = SoftCable(10);
  const DloModel m = DloModel::FromSpec(sp, ElasticOptions{}).value();
  DloState s = MakeInitialState(m, geometry::Pose::Identity());
  geometry::Pose bad = geometry::Pose::Identity();
  bad.translation().x() = NAN;
  const StepOutput out = Step(m, StepInput{bad, true, 1e-3, &testing::EmptyScene()}, &s);
  EXPECT_TRUE(out.input_rejected);
  EXPECT_TRUE(out.device.force.allFinite());
  for (const auto& p : s.p_WN) EXPECT_TRUE(p.allFinite());
  // A wild jump of the device is clamped in force and never diverges.
  const StepOutput jump = Step(m, StepInput{geometry::MakePose({5, 0, 0}), true, 1e-3, &testing::EmptyScene()}, &s);
  EXPECT_LE(jump.device.force.norm(), m.options().max_force + 1e-9);
  for (const auto& p : s.p_WN) EXPECT_TRUE(p.allFinite());
}

GTEST_TEST(ElasticRodTest, DeterministicBitForBit) {
  world::DloSpec sp = SoftCable(15);
  const DloModel m = DloModel::FromSpec(sp, ElasticOptions{}).value();
  DloState a = MakeInitialState(m, geometry::Pose::Identity());
  DloState b = MakeInitialState(m, geometry::Pose::Identity());
  for (int i = 0; i < 200; ++i) {
    const geometry::Pose X = geometry::MakePose({0.001 * i, 0, 0});
    Step(m, StepInput{X, true, 1e-3, &testing::EmptyScene()}, &a);
    Step(m, StepInput{X, true, 1e-3, &testing::EmptyScene()}, &b);
  }
  for (size_t i = 0; i < a.p_WN.size(); ++i) EXPECT_EQ(a.p_WN[i], b.p_WN[i]);
}

}  // namespace
}  // namespace virep::dlo

namespace virep::dlo {
namespace {

// A 0.3 m cable gripped at V1 with the paper's material, for contact tests.
world::DloSpec Cable(double length = 0.3, int segments = 20) {
  world::DloSpec s;
  s.model = "elastic";
  s.length = length;
  s.radius = 0.004;
  s.density = 1100;
  s.youngs_modulus = 5e7;
  s.poisson = 0.45;
  s.segments = segments;
  s.grasp = length;
  return s;
}

world::Scene BlockScene(const world::DloSpec& dlo) {
  // Block id 7, top face at z = 0.05, x in [-0.2, 0.2].
  std::vector<world::SceneObject> objects = {testing::Box(7, {0.4, 0.2, 0.1}, {0, 0, 0})};
  return world::Scene::Make("block", {0, 0, -9.81}, std::move(objects), dlo).value();
}

// A released cable lying on a face, with gravity tilted by theta along the cable (the same as a
// slope), `seconds` long: how far V0 moved. Friction of the block: the defaults (mu_s 0.6,
// mu_d 0.4: friction angles 31.0 and 21.8 deg) unless given.
double SlideOnSlope(double theta_deg, double seconds, double mu_s = -1, double mu_d = -1) {
  const world::DloSpec spec = Cable();
  const double th = theta_deg * M_PI / 180;
  // 3 m long: the sliding cable stays on it.
  std::vector<world::SceneObject> objects = {testing::Box(7, {3.0, 0.2, 0.1}, {1.2, 0, 0})};
  objects[0].friction_static = mu_s;
  objects[0].friction_dynamic = mu_d;
  world::DloSpec lying = spec;
  lying.initial_gripper = geometry::MakePose({0.15, 0, 0.05 + spec.radius});
  const world::Scene scene =
      world::Scene::Make("slope", {9.81 * std::sin(th), 0, -9.81 * std::cos(th)}, std::move(objects), lying).value();
  const DloModel m = DloModel::FromSpec(lying).value();
  DloState s = MakeInitialState(m, lying.initial_gripper);
  const double x0 = s.p_WN[0].x();
  for (int i = 0; i < std::lround(seconds * 1000); ++i) Step(m, StepInput{lying.initial_gripper, false, 1e-3, &scene}, &s);
  return s.p_WN[0].x() - x0;
}

// Static friction without creep: between the friction angles the cable stays put for 10 s
// (before: 3.4 mm/s of creep, g sin(theta) dt per substep); the stick/slide threshold is
// atan(mu_s) = 31.0 deg within 1 deg.
GTEST_TEST(ElasticContactTest, StaticFrictionHoldsWithoutCreepUpToTheFrictionAngle) {
  const double moved = SlideOnSlope(27.0, 10.0);
  std::printf("27 deg for 10 s: moved %.2e m\n", moved);
  EXPECT_LT(std::abs(moved), 1e-5);
  EXPECT_LT(std::abs(SlideOnSlope(30.0, 1.0)), 1e-5);
  EXPECT_GT(SlideOnSlope(32.0, 1.0), 0.01);
}

// Sliding: above the friction angle the cable accelerates at g (sin - mu_d cos) within 1 %, and
// an object's own coefficients count (polished: mu 0.2 / 0.1 lets it slide at 27 deg).
GTEST_TEST(ElasticContactTest, SlidingAcceleratesAtCoulombsRateWithTheObjectsFriction) {
  const double th = 40.0 * M_PI / 180, t = 0.5;
  const double a = 2 * SlideOnSlope(40.0, t) / (t * t);
  const double want = 9.81 * (std::sin(th) - 0.4 * std::cos(th));
  std::printf("40 deg: a = %.4f m/s^2 (g (sin - mu_d cos) = %.4f)\n", a, want);
  EXPECT_NEAR(a, want, 0.01 * want);
  const double th27 = 27.0 * M_PI / 180;
  const double a27 = 2 * SlideOnSlope(27.0, t, 0.2, 0.1) / (t * t);
  EXPECT_NEAR(a27, 9.81 * (std::sin(th27) - 0.1 * std::cos(th27)), 0.01 * a27);
}

// A released cable lying across a slope (its axis horizontal, gravity tilted by theta across
// it) on a wide face, or on a level face thrown sideways at v0: after `seconds`, how far its
// centre moved down the slope, its speed, and the speed its sections' spin about the axis gives
// the surface (|omega . d3| r: equal to the speed when it rolls without slipping).
struct Rolled {
  double distance, speed, spin_speed;
};
Rolled RollAcross(double theta_deg, double v0, double seconds, bool rolling) {
  const world::DloSpec spec = Cable();
  const double th = theta_deg * M_PI / 180;
  std::vector<world::SceneObject> objects = {testing::Box(7, {3.0, 0.6, 0.1}, {1.2, 0, 0})};
  world::DloSpec lying = spec;
  lying.initial_gripper = geometry::MakePose({0, 0.15, 0.05 + spec.radius},
                                             Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  const world::Scene scene =
      world::Scene::Make("slope", {9.81 * std::sin(th), 0, -9.81 * std::cos(th)}, std::move(objects), lying).value();
  ElasticOptions o;
  o.rolling = rolling;
  const DloModel m = DloModel::FromSpec(lying, o).value();
  DloState s = MakeInitialState(m, lying.initial_gripper);
  for (auto& v : s.v) v = Eigen::Vector3d(v0, 0, 0);
  const auto centre = [&] {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : s.p_WN) c += p / static_cast<double>(s.p_WN.size());
    return c;
  };
  const Eigen::Vector3d c0 = centre();
  for (int i = 0; i < std::lround(seconds * 1000); ++i) Step(m, StepInput{lying.initial_gripper, false, 1e-3, &scene}, &s);
  double speed = 0, spin = 0;
  for (const auto& v : s.v) speed += v.x() / static_cast<double>(s.v.size());
  for (size_t j = 0; j < s.omega.size(); ++j) {
    const Eigen::Vector3d axis = (s.p_WN[j + 1] - s.p_WN[j]).normalized();
    spin += std::abs(s.omega[j].dot(axis)) * spec.radius / static_cast<double>(s.omega.size());
  }
  return {centre().x() - c0.x(), speed, spin};
}

// Rolling (issue 10): a round cable across a 10 degree slope rolls down at
// g sin(theta) / (1 + I / (m r^2)) = 2/3 g sin(theta) (a solid section, I = m r^2 / 2) without
// slipping, since its contacts need only tan(theta) / 3 = 0.06 of mu_s 0.6; where its contacts
// cannot roll it, it sticks (tan 10 deg < 0.6).
GTEST_TEST(ElasticContactTest, RoundCableRollsDownASlopeAtTwoThirdsOfGSinTheta) {
  const double th = 10.0 * M_PI / 180, t = 0.5;
  const Rolled r = RollAcross(10.0, 0.0, t, true);
  const double a = 2 * r.distance / (t * t), want = 2.0 / 3.0 * 9.81 * std::sin(th);
  std::printf("across a 10 deg slope: a = %.4f m/s^2 (2/3 g sin = %.4f), speed %.4f m/s, spin r w %.4f m/s\n", a, want,
              r.speed, r.spin_speed);
  EXPECT_NEAR(a, want, 0.01 * want);
  EXPECT_NEAR(r.spin_speed, r.speed, 0.01 * r.speed);  // Without slipping.
  EXPECT_LT(std::abs(RollAcross(10.0, 0.0, t, false).distance), 1e-5);
}

// Thrown sideways at v0 onto a level face, a round cable slides, its friction spins it up, and
// from t = v0 / (3 mu_d g) it rolls on at v0 / (1 + I / (m r^2)) = 2/3 v0 (the bowling ball's
// problem); without rolling it stops after v0 / (mu_d g).
GTEST_TEST(ElasticContactTest, ThrownSidewaysACableSlidesThenRollsOnAtTwoThirdsOfItsSpeed) {
  const double v0 = 0.3;
  const Rolled r = RollAcross(0.0, v0, 0.2, true);
  std::printf("thrown at %.2f m/s: after 0.2 s %.4f m/s (2/3 v0 = %.4f), spin r w %.4f m/s\n", v0, r.speed, 2 * v0 / 3,
              r.spin_speed);
  EXPECT_NEAR(r.speed, 2 * v0 / 3, 0.01 * v0);
  EXPECT_NEAR(r.spin_speed, r.speed, 0.01 * r.speed);
  const Rolled slid = RollAcross(0.0, v0, 0.2, false);
  EXPECT_LT(std::abs(slid.speed), 1e-6);
  EXPECT_NEAR(slid.distance, v0 * v0 / (2 * 0.4 * 9.81), 0.02 * slid.distance);
}

// Lowered onto a block, a cable held at one end first touches with its (sagging) free end, then
// lies down along the face.
GTEST_TEST(ElasticContactTest, LoweredCableTouchesWithItsFreeEndThenLiesDown) {
  const world::DloSpec spec = Cable();
  const world::Scene scene = BlockScene(spec);
  const DloModel m = DloModel::FromSpec(spec).value();
  // Held level, V1 at x = 0.15, so the cable spans x in [-0.15, 0.15] above the block.
  const auto held = [](double z) { return geometry::MakePose({0.15, 0, z}); };
  DloState s = MakeInitialState(m, held(0.15));
  for (int i = 0; i < 500; ++i) Step(m, StepInput{held(0.15), true, 1e-3, &scene}, &s);  // Sag.
  int first_edge = -1;
  for (int i = 0; i < 6000 && first_edge < 0; ++i) {
    const double z = std::max(0.054, 0.15 - 0.02 * i * 1e-3);
    Step(m, StepInput{held(z), true, 1e-3, &scene}, &s);
    for (const auto& c : s.contacts) {
      if (c.lambda_n > 0) first_edge = c.edge;
    }
  }
  EXPECT_EQ(first_edge, 0) << "the free end should touch first";
  for (int i = 0; i < 1500; ++i) Step(m, StepInput{held(0.054), true, 1e-3, &scene}, &s);
  int touching = 0;
  for (const auto& p : s.p_WN) touching += p.z() < 0.05 + 0.004 + 0.001;
  EXPECT_GT(touching, 15);
  // No node sinks into the block by more than a fraction of the radius.
  for (const auto& p : s.p_WN) EXPECT_GT(p.z(), 0.05 + 0.004 - 0.001);
  // The contact-state pipeline sees one face contact (segments merged along the polyline).
  contact::ContactSelector selector(scene, m, contact::ContactParams{});
  EXPECT_EQ(selector.Update(s.p_WN).ToString(), "E/F,7");
}

// Dragged across the block past its edge, the cable drapes over the edge: part on the top face,
// the free part hanging below it.
GTEST_TEST(ElasticContactTest, CableDraggedOverAnEdgeDrapes) {
  const world::DloSpec spec = Cable(0.3, 24);
  const world::Scene scene = BlockScene(spec);
  const DloModel m = DloModel::FromSpec(spec).value();
  // Lying on the top face, V0 towards -x, then dragged -x so that V0 passes the edge at -0.2.
  const auto at = [](double x) { return geometry::MakePose({x, 0, 0.0545}); };
  DloState s = MakeInitialState(m, at(0.05));
  for (int i = 0; i < 300; ++i) Step(m, StepInput{at(0.05), true, 1e-3, &scene}, &s);
  for (int i = 0; i < 3000; ++i) Step(m, StepInput{at(0.05 - 0.05 * i * 1e-3), true, 1e-3, &scene}, &s);
  for (int i = 0; i < 1000; ++i) Step(m, StepInput{at(-0.1), true, 1e-3, &scene}, &s);
  // V0 is 0.2 m from the gripper at x = -0.1 + ...: beyond the edge and hanging below the top.
  EXPECT_LT(s.p_WN.front().x(), -0.2);
  EXPECT_LT(s.p_WN.front().z(), 0.05);
  EXPECT_GT(s.p_WN.back().z(), 0.05);
  contact::ContactSelector selector(scene, m, contact::ContactParams{});
  const std::string state = selector.Update(s.p_WN).ToString();
  EXPECT_TRUE(state == "E/F,7" || state == "E/F,7 & E/F,7") << state;
}

// Pressed into a face with ten times its weight through the virtual coupling, the cable does not
// penetrate more than a small fraction of its radius and the operator feels the push.
GTEST_TEST(ElasticContactTest, PressingHardDoesNotPenetrate) {
  const world::DloSpec spec = Cable(0.2, 10);
  const world::Scene scene = BlockScene(spec);
  const DloModel m = DloModel::FromSpec(spec).value();
  const double weight = m.mass() * 9.81;
  // Coupling 800 N/m: a device 10 weights / 800 below the resting height presses with ~10 W.
  const double press = 10 * weight / m.options().coupling_stiffness;
  const auto held = [&](double dz) { return geometry::MakePose({0.1, 0, 0.054 - dz}); };
  DloState s = MakeInitialState(m, held(0));
  StepOutput out;
  for (int i = 0; i < 2000; ++i) out = Step(m, StepInput{held(press * std::min(1.0, i / 500.0)), true, 1e-3, &scene}, &s);
  double deepest = 0;
  for (const auto& p : s.p_WN) deepest = std::max(deepest, 0.054 - p.z());
  std::printf("pressing with %.3f N (10 weights): deepest penetration %.2e m (radius 4e-3)\n",
              out.device.force.norm(), deepest);
  EXPECT_LT(deepest, 0.1 * spec.radius);
  EXPECT_GT(out.device.force.z(), 5 * weight);  // The face pushes back through the coupling.
}

// The rigid RLO as a proxy: pressed into a face with 10x its weight it stays on the face, and
// the device force is what the face pushes back with; a kinematic RLO would sink with the device.
// A 0.2 m rigid RLO as a proxy body over the block.
world::DloSpec RigidProxy() {
  world::DloSpec spec = Cable(0.2, 1);
  spec.model = "rigid";
  spec.proxy = true;
  return spec;
}

GTEST_TEST(RigidProxyTest, PressedIntoAFaceDoesNotPenetrate) {
  const world::DloSpec spec = RigidProxy();
  const world::Scene scene = BlockScene(spec);
  const DloModel m = DloModel::FromSpec(spec).value();
  const double weight = m.mass() * 9.81;
  const double press = 10 * weight / m.options().coupling_stiffness;
  DloState s = MakeInitialState(m, geometry::MakePose({0.1, 0, 0.054}));
  StepOutput out;
  for (int i = 0; i < 1500; ++i) {
    const double dz = press * std::min(1.0, i / 500.0);
    out = Step(m, StepInput{geometry::MakePose({0.1, 0, 0.054 - dz}), true, 1e-3, &scene}, &s);
  }
  for (const auto& p : s.p_WN) EXPECT_GT(p.z(), 0.054 - 0.1 * spec.radius);
  EXPECT_NEAR(out.device.force.z(), 10 * weight, 2 * weight);
  // Even a device 5 cm inside the block leaves the proxy outside it.
  for (int i = 0; i < 500; ++i) Step(m, StepInput{geometry::MakePose({0.1, 0, 0.004}), true, 1e-3, &scene}, &s);
  for (const auto& p : s.p_WN) EXPECT_GT(p.z(), 0.054 - 0.1 * spec.radius);
  // Lifted again, it follows the device.
  for (int i = 0; i < 800; ++i) Step(m, StepInput{geometry::MakePose({0.1, 0, 0.1}), true, 1e-3, &scene}, &s);
  EXPECT_NEAR(s.X_WG.translation().z(), 0.1, 2e-3);
}

// Where the contacts push (the station's local stiffness axis): the face's normal, also when
// friction tilts the force the hand feels (the proxy pressed onto the top face and dragged
// sideways: the force leans by the friction angle); nothing in free space.
GTEST_TEST(RigidProxyTest, ContactsPushAlongTheFacesNormalWhateverTheForceLeans) {
  const world::DloSpec spec = RigidProxy();
  const world::Scene scene = BlockScene(spec);
  const DloModel m = DloModel::FromSpec(spec).value();
  const double press = 10 * m.mass() * 9.81 / m.options().coupling_stiffness;
  DloState s = MakeInitialState(m, geometry::MakePose({0.1, 0, 0.054}));
  EXPECT_TRUE(ContactPushDirection(s).isZero());
  StepOutput out;
  for (int i = 0; i < 1000; ++i) {
    const double dz = press * std::min(1.0, i / 300.0), y = i < 500 ? 0.0 : 1e-4 * (i - 500);  // 0.1 m/s
    out = Step(m, StepInput{geometry::MakePose({0.1, y, 0.054 - dz}), true, 1e-3, &scene}, &s);
  }
  const Eigen::Vector3d push = ContactPushDirection(s), f = out.device.force.normalized();
  const double push_deg = std::acos(std::min(1.0, push.z())) * 180 / M_PI;
  const double force_deg = std::acos(std::min(1.0, f.z())) * 180 / M_PI;
  std::printf("dragged: the force leans %.1f deg, the push %.3f deg\n", force_deg, push_deg);
  EXPECT_NEAR(push.norm(), 1.0, 1e-12);
  EXPECT_LT(push_deg, 0.5);
  EXPECT_GT(force_deg, 10.0);
  // Lifted off: no push.
  for (int i = 0; i < 500; ++i) Step(m, StepInput{geometry::MakePose({0.1, 0.05, 0.2}), true, 1e-3, &scene}, &s);
  EXPECT_TRUE(ContactPushDirection(s).isZero());
}

// The rule of the push direction: sum lambda_n n over the contacts that push (lambda_n > 0),
// normalised; a contact that does not push (lambda_n <= 0, a NaN) adds nothing; pushes that
// cancel (a cable pinched between two opposite faces) leave no direction; none: zero.
GTEST_TEST(RigidProxyTest, PushDirectionIsTheWeightedSumOfThePushingNormals) {
  const DloModel m = DloModel::FromSpec(RigidProxy()).value();
  DloState s = MakeInitialState(m, geometry::MakePose({0.1, 0, 0.054}));
  auto contact = [](const Eigen::Vector3d& n, double lambda) {
    SimContact c;
    c.n_W = n.normalized();
    c.lambda_n = lambda;
    return c;
  };
  s.contacts = {contact({0, 0, 1}, 3.0), contact({1, 0, 0}, 1.0), contact({0, 1, 0}, -5.0), contact({0, -1, 0}, 0.0),
                contact({0, 1, 0}, NAN)};
  EXPECT_TRUE(ContactPushDirection(s).isApprox(Eigen::Vector3d(1, 0, 3).normalized(), 1e-12));
  s.contacts = {contact({0, 0, 1}, 2.0), contact({0, 0, -1}, 2.0)};
  EXPECT_TRUE(ContactPushDirection(s).isZero());
  s.contacts = {contact({0, 0, 1}, 2.0), contact({0, 0, -1}, 2.0 * (1 - 1e-9))};  // all but cancelled
  EXPECT_TRUE(ContactPushDirection(s).isZero());
  s.contacts = {contact({0, 0, 1}, -1.0)};
  EXPECT_TRUE(ContactPushDirection(s).isZero());
  s.contacts.clear();
  EXPECT_TRUE(ContactPushDirection(s).isZero());
}

// No tunnelling at hand speeds: a cable swung at 1 m/s into a 1 cm thin plate (the device goes
// on through it) stays in front of the plate.
GTEST_TEST(ElasticContactTest, OneMeterPerSecondImpactDoesNotTunnel) {
  const world::DloSpec spec = Cable(0.2, 20);
  // Plate: x in [-0.01, 0], large in y and z. The cable points at it along -x.
  const world::Scene scene = world::Scene::Make(
      "plate", {0, 0, -9.81}, {testing::Box(3, {0.01, 0.4, 0.4}, {-0.005, 0, 0})}, spec).value();
  const DloModel m = DloModel::FromSpec(spec).value();
  DloState s = MakeInitialState(m, geometry::MakePose({0.25, 0, 0}));
  for (int i = 0; i < 300; ++i) {
    // From V0 at x = 0.05 to the gripper 5 cm behind the plate's back face, at 1 m/s.
    const double x = std::max(-0.06, 0.25 - 1.0 * i * 1e-3);
    Step(m, StepInput{geometry::MakePose({x, 0, 0}), true, 1e-3, &scene}, &s);
    for (const auto& p : s.p_WN) {
      const bool inside_plate = p.x() < spec.radius * 0.5 && p.x() > -0.01 - spec.radius * 0.5 &&
                                std::abs(p.y()) < 0.2 && std::abs(p.z()) < 0.2;
      ASSERT_FALSE(inside_plate) << "frame " << i << ": node at " << p.transpose();
      ASSERT_GT(p.x(), -0.01) << "frame " << i << ": the cable passed through the plate";
    }
  }
}

}  // namespace
}  // namespace virep::dlo
