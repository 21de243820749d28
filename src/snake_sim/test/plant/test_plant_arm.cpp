// ArmPlant: exact with the errors off, each error source doing what it models, and open-loop accuracy and
// repeatability of the thesis's order with the shipped defaults.
#include <snake_sim/plant/arm_plant.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace {

namespace sk = snake_kinematics;
using snake_sim::plant::ArmPlant;
using snake_sim::plant::MotorVector;
using snake_sim::plant::PlantOptions;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

sk::ArmModel model() { return sk::loadArmModel(SNAKE_ARM_YAML); }
PlantOptions defaults() { return snake_sim::plant::loadPlantOptions(SNAKE_SIM_ARM_PLANT_YAML); }

/// Random in-limit configurations (joints within 2/3 of their limits, feed anywhere in its range).
std::vector<sk::DofVector> randomPoses(const sk::ArmModel& m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<sk::DofVector> poses;
  for (int k = 0; k < n; ++k) {
    sk::DofVector x;
    x[0] = m.feed.lower + 0.5 * (1.0 + u(rng)) * (m.feed.upper - m.feed.lower);
    for (int j = 1; j < sk::kNumDof; ++j) x[j] = u(rng) * (2.0 / 3.0) * m.dh[j - 1].upper;
    EXPECT_TRUE(m.withinLimits(x));
    poses.push_back(x);
  }
  return poses;
}

/// Drives the plant from @p from to @p to in joint steps of at most 1 deg, as the driver would; returns the state.
const snake_sim::plant::PlantState& move(ArmPlant* plant, const sk::DofVector& from, const sk::DofVector& to) {
  const double span = (sk::jointsOf(to) - sk::jointsOf(from)).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / kDeg)));
  for (int s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    plant->update(plant->motorAnglesFor(from + t * (to - from)), 0.01);
  }
  return plant->state();
}

TEST(ArmPlant, ErrorsOffGivesTheNominalForwardKinematics) {
  const sk::ArmModel m = model();
  ArmPlant plant(m, defaults().withoutErrors());
  const sk::CableDrive drive(m);
  double worst = 0.0;
  for (const sk::DofVector& x : randomPoses(m, 40, 11)) {
    const MotorVector motors = plant.motorAnglesFor(x);
    const auto& st = plant.update(motors, 0.01);
    sk::CableVector cable;
    for (int i = 0; i < sk::kNumCables; ++i) cable[i] = motors[i];
    const sk::JointVector q = drive.motorAnglesToJoints(cable, sk::jointsOf(x));
    const sk::Pose nominal = sk::forwardKinematics(m, sk::makeDof(x[0], q));
    const double d = (st.tool0.translation() - nominal.translation()).norm();
    worst = std::max(worst, d);
    EXPECT_LE(d, 1e-6);
    EXPECT_LE(sk::rotationDistance(st.tool0, nominal), 1e-6);
    // The cable inverse of the commanded motors is the commanded pose itself.
    EXPECT_LE((st.tool0.translation() - sk::forwardKinematics(m, x).translation()).norm(), 1e-6);
    EXPECT_NEAR(st.dof[0], x[0], 1e-12);
    EXPECT_TRUE(st.cable_converged);
    EXPECT_LE((st.probe.translation() - (nominal * m.end_effector.probe).translation()).norm(), 1e-6);
    EXPECT_LE((st.camera_link.translation() - (nominal * m.end_effector.camera).translation()).norm(), 1e-6);
  }
  std::printf("errors off: worst tip deviation from the nominal FK %.3g m\n", worst);
}

TEST(ArmPlant, ZeroOffsetsAreSeededAndAddedToTheJoints) {
  const sk::ArmModel m = model();
  PlantOptions o = defaults().withoutErrors();
  o.zero_offsets.enabled = true;
  ArmPlant a(m, o), b(m, o);
  EXPECT_EQ(a.zeroOffsets(), b.zeroOffsets());
  EXPECT_GT(a.zeroOffsets().cwiseAbs().maxCoeff(), 0.05 * kDeg);
  EXPECT_LT(a.zeroOffsets().cwiseAbs().maxCoeff(), 5.0 * o.zero_offsets.std_dev);
  o.seed += 1;
  ArmPlant c(m, o);
  EXPECT_NE(a.zeroOffsets(), c.zeroOffsets());
  const sk::DofVector x = randomPoses(m, 1, 3)[0];
  const auto& st = a.update(a.motorAnglesFor(x), 0.01);
  EXPECT_LE((sk::jointsOf(st.dof) - sk::jointsOf(x) - a.zeroOffsets()).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(ArmPlant, LinkLengthErrorsPerturbTheModel) {
  const sk::ArmModel m = model();
  PlantOptions o = defaults().withoutErrors();
  o.link_lengths.enabled = true;
  ArmPlant plant(m, o);
  double largest = 0.0;
  for (int i = 0; i < sk::kNumJoints; ++i)
    largest = std::max(largest, std::fabs(plant.trueModel().dh[i].a - m.dh[i].a));
  EXPECT_GT(largest, 1e-5);
  EXPECT_LT(largest, 5.0 * o.link_lengths.std_dev);
  // On the straight arm the tip moves along x by the sum of the length errors.
  const auto& st = plant.update(plant.motorAnglesFor(sk::DofVector::Zero()), 0.01);
  double expected = plant.trueModel().tool.translation().norm() - m.tool.translation().norm();
  for (int i = 0; i < sk::kNumJoints; ++i) expected += plant.trueModel().dh[i].a - m.dh[i].a;
  EXPECT_NEAR(st.tool0.translation().x() - sk::forwardKinematics(m, sk::DofVector::Zero()).translation().x(), expected,
              1e-9);
}

TEST(ArmPlant, BacklashLagsBehindAReversal) {
  const sk::ArmModel m = model();
  PlantOptions o = defaults().withoutErrors();
  o.backlash.enabled = true;
  o.backlash.dead_band = 0.2 * kDeg;
  ArmPlant plant(m, o);
  sk::DofVector x = sk::DofVector::Zero();
  plant.update(plant.motorAnglesFor(x), 0.01);
  x[3] = 2.0 * kDeg;  // snake_joint_3 up: it trails by half the dead band
  auto q = plant.update(plant.motorAnglesFor(x), 0.01).dof;
  EXPECT_NEAR(q[3], x[3] - 0.1 * kDeg, 1e-7);
  x[3] -= 0.15 * kDeg;  // a reversal inside the dead band: the joint does not move
  q = plant.update(plant.motorAnglesFor(x), 0.01).dof;
  EXPECT_NEAR(q[3], 1.9 * kDeg, 1e-7);
  x[3] -= 0.15 * kDeg;  // past the band: it follows, now leading by half the band
  q = plant.update(plant.motorAnglesFor(x), 0.01).dof;
  EXPECT_NEAR(q[3], x[3] + 0.1 * kDeg, 1e-7);
  EXPECT_LT(plant.state().dof_velocity[3], 0.0);
  for (int j = 1; j < sk::kNumDof; ++j)
    if (j != 3) {
      EXPECT_NEAR(q[j], 0.0, 1e-7) << j;
    }
}

TEST(ArmPlant, ElasticityMakesTheStraightArmSag) {
  const sk::ArmModel m = model();
  PlantOptions o = defaults().withoutErrors();
  o.elasticity.enabled = true;
  ArmPlant plant(m, o);
  const auto& st = plant.update(plant.motorAnglesFor(sk::DofVector::Zero()), 0.01);
  const Eigen::Vector3d d = st.tool0.translation() - sk::forwardKinematics(m, sk::DofVector::Zero()).translation();
  std::printf(
      "straight horizontal arm: tip sag %.1f mm (dz), %.2f mm sideways, %.2f mm along; joint 2 deflects "
      "%.3f deg, stiffness K22 %.0f N m/rad\n",
      -1e3 * d.z(), 1e3 * d.y(), 1e3 * d.x(), st.sag[1] / kDeg, plant.jointStiffness(sk::JointVector::Zero())(1, 1));
  EXPECT_LT(d.z(), -0.010);  // tens of mm down
  EXPECT_GT(d.z(), -0.060);
  EXPECT_LT(std::fabs(d.y()), 1e-6);  // no yaw torque on the straight arm
  // The payload is what the arm carries: without it the sag is smaller.
  o.elasticity.payload_mass = 0.0;
  ArmPlant light(m, o);
  const auto& sl = light.update(light.motorAnglesFor(sk::DofVector::Zero()), 0.01);
  EXPECT_GT(sl.tool0.translation().z(), st.tool0.translation().z() + 0.003);
  // Pointing the arm down (pitch joints folded) changes the lever, so the sag depends on the pose.
  sk::DofVector bent = sk::DofVector::Zero();
  for (int j = 2; j <= 16; j += 2) bent[j] = 20.0 * kDeg;
  ArmPlant nominal(m, o.withoutErrors());
  const auto& sb = plant.update(plant.motorAnglesFor(bent), 0.01);
  const auto& nb = nominal.update(nominal.motorAnglesFor(bent), 0.01);
  EXPECT_GT((sb.tool0.translation() - nb.tool0.translation()).norm(), 1e-4);
  EXPECT_LT((sb.tool0.translation() - nb.tool0.translation()).norm(), std::fabs(d.z()) * 1.5);
}

TEST(ArmPlant, RefusesBadInput) {
  ArmPlant plant(model(), defaults());
  MotorVector m{};
  EXPECT_THROW(plant.update(m, -0.01), std::invalid_argument);
  m[4] = std::nan("");
  EXPECT_THROW(plant.update(m, 0.01), std::invalid_argument);
}

// The thesis's open-loop figures (SPEC section 3): absolute accuracy ~20 mm, repeatability ~10 mm.
TEST(ArmPlant, OpenLoopAccuracyAndRepeatabilityOfTheThesisOrder) {
  const sk::ArmModel m = model();
  ArmPlant plant(m, defaults());
  const std::vector<sk::DofVector> targets = randomPoses(m, 40, 2024);
  const std::vector<sk::DofVector> starts = randomPoses(m, 8, 77);

  // Absolute: every target approached from the previous one, true tip against the nominal FK of the command.
  std::vector<double> abs_err;
  sk::DofVector at = sk::DofVector::Zero();
  plant.update(plant.motorAnglesFor(at), 0.01);
  for (const sk::DofVector& x : targets) {
    const auto& st = move(&plant, at, x);
    at = x;
    abs_err.push_back((st.tool0.translation() - sk::forwardKinematics(m, x).translation()).norm());
  }
  double mean_abs = 0.0;
  for (double e : abs_err) mean_abs += e / abs_err.size();
  const double max_abs = *std::max_element(abs_err.begin(), abs_err.end());
  std::vector<double> sorted = abs_err;
  std::sort(sorted.begin(), sorted.end());

  // Repeatability (ISO 9283 RP = mean(l) + 3 std(l), l = distance to the barycentre of the reached positions):
  // every target reached from each of the start poses, so backlash settles on different sides.
  std::vector<double> rp;
  for (const sk::DofVector& x : targets) {
    std::vector<Eigen::Vector3d> reached;
    for (const sk::DofVector& s : starts) {
      move(&plant, at, s);
      reached.push_back(move(&plant, s, x).tool0.translation());
      at = x;
    }
    Eigen::Vector3d bary = Eigen::Vector3d::Zero();
    for (const auto& p : reached) bary += p / reached.size();
    double mean_l = 0.0, var_l = 0.0;
    for (const auto& p : reached) mean_l += (p - bary).norm() / reached.size();
    for (const auto& p : reached) var_l += std::pow((p - bary).norm() - mean_l, 2) / (reached.size() - 1);
    rp.push_back(mean_l + 3.0 * std::sqrt(var_l));
  }
  double mean_rp = 0.0;
  for (double r : rp) mean_rp += r / rp.size();
  const double max_rp = *std::max_element(rp.begin(), rp.end());

  std::printf("open loop over %zu in-limit poses: absolute tip error mean %.1f mm, median %.1f mm, max %.1f mm\n",
              abs_err.size(), 1e3 * mean_abs, 1e3 * sorted[sorted.size() / 2], 1e3 * max_abs);
  std::printf("repeatability (ISO 9283 RP, %zu approaches per pose): mean %.1f mm, max %.1f mm\n", starts.size(),
              1e3 * mean_rp, 1e3 * max_rp);
  EXPECT_GE(mean_abs, 0.008);
  EXPECT_LE(mean_abs, 0.040);
  EXPECT_GE(mean_rp, 0.002);
  EXPECT_LE(mean_rp, 0.015);
}

}  // namespace
