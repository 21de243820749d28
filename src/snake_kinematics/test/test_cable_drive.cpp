#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <snake_common/options.h>

#include "snake_kinematics/cable_drive.h"

namespace sk = snake_kinematics;

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string shippedYaml() {
  std::ifstream in(SNAKE_ARM_YAML);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped arm with an explicit disc offset h (the hand computations below use h = 15 mm).
sk::ArmModel modelWithDiscOffset(const std::string& value) {
  std::string y = shippedYaml();
  const std::string key = "cable_drive:\n";
  const std::size_t at = y.find(key);
  EXPECT_NE(at, std::string::npos);
  y.insert(at + key.size(), "  disc_offset: " + value + "\n");
  return sk::parseArmModel(y);
}

sk::JointVector randomJoints(std::mt19937& rng) {
  sk::JointVector q;
  for (int i = 0; i < sk::kNumJoints; ++i) q[i] = std::uniform_real_distribution<double>(-30 * kDeg, 30 * kDeg)(rng);
  return q;
}

}  // namespace

TEST(CableDrive, DiscOffsetDefaultAndValidation) {
  // Default: link radius * tan(30 deg / 2) = 0.045 * 0.267949192 = 0.012057714 m.
  const sk::ArmModel m = sk::loadArmModel(SNAKE_ARM_YAML);
  EXPECT_NEAR(m.cable_drive.disc_offset, 0.045 * std::tan(15 * kDeg), 1e-15);
  EXPECT_DOUBLE_EQ(modelWithDiscOffset("0.015").cable_drive.disc_offset, 0.015);
  // Must exceed hole_radius * tan(15 deg) = 0.0107 m (positive gaps) and fit twice on the 61 mm link.
  EXPECT_THROW(modelWithDiscOffset("0.010"), snake_common::OptionsError);
  EXPECT_THROW(modelWithDiscOffset("0.031"), snake_common::OptionsError);
  EXPECT_THROW(modelWithDiscOffset(".nan"), snake_common::OptionsError);
  try {
    modelWithDiscOffset("0.010");
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.keyPath(), "cable_drive.disc_offset");
  }
}

TEST(CableDrive, HoleAnglesAndLevers) {
  const sk::CableDrive drive(sk::loadArmModel(SNAKE_ARM_YAML));
  // phi = (s + 8 k) * 15 deg; cables of one segment 120 deg apart; all 24 holes distinct, 15 deg apart.
  EXPECT_NEAR(drive.holeAngle(0), 0.0, 1e-15);
  EXPECT_NEAR(drive.holeAngle(1), 120 * kDeg, 1e-14);
  EXPECT_NEAR(drive.holeAngle(2), 240 * kDeg, 1e-14);
  EXPECT_NEAR(drive.holeAngle(3), 15 * kDeg, 1e-14);
  EXPECT_NEAR(drive.holeAngle(23), (7 + 16) * 15 * kDeg, 1e-13);
  std::vector<double> angles;
  for (int c = 0; c < sk::kNumCables; ++c) angles.push_back(std::fmod(drive.holeAngle(c) / kDeg + 1e-9, 360.0));
  std::sort(angles.begin(), angles.end());
  for (int c = 0; c < sk::kNumCables; ++c) EXPECT_NEAR(angles[c], 15.0 * c, 1e-6);
  // Yaw joint 1 (beta = 0): lever y = r cos(phi).  Pitch joint 2 (beta = 90 deg): lever = r sin(phi).
  EXPECT_NEAR(drive.holeLever(1, 0), 0.040, 1e-15);
  EXPECT_NEAR(drive.holeLever(2, 0), 0.0, 1e-15);
  EXPECT_NEAR(drive.holeLever(2, 1), 0.040 * std::sin(120 * kDeg), 1e-15);
  // Joint 3 is twisted back (beta = 0), joint 4 again 90 deg.
  EXPECT_NEAR(drive.holeLever(3, 3), 0.040 * std::cos(15 * kDeg), 1e-15);
  EXPECT_NEAR(drive.holeLever(4, 3), 0.040 * std::sin(15 * kDeg), 1e-15);
  EXPECT_EQ(sk::CableDrive::lastJoint(0), 2);
  EXPECT_EQ(sk::CableDrive::lastJoint(23), 16);
}

TEST(CableDrive, HandComputedCase) {
  // h = 0.015 m, r = 0.040 m.  Gap across joint j: g = 2 (h cos(theta/2) - y sin(theta/2)), g(0) = 2h = 0.030 m.
  //
  // Case A: joint 1 (yaw, beta_1 = 0) at +20 deg, all others 0.  cos 10 = 0.984807753, sin 10 = 0.173648178.
  //  cable 0 (s0 k0, phi 0):     y = 0.040              dl = 2(0.015*0.984807753 - 0.040*0.173648178) - 0.030
  //                                                        = 2(0.014772116 - 0.006945927) - 0.030 = -0.014347622 m
  //  cable 1 (s0 k1, phi 120):   y = 0.040 cos120 = -0.020  dl = 2(0.014772116 + 0.003472964) - 0.030 = +0.006490160 m
  //  cable 3 (s1 k0, phi 15):    y = 0.040 cos15 = 0.038637033 (segment 1's cable crosses joint 1: coupling)
  //                                                     dl = 2(0.014772116 - 0.006709239) - 0.030 = -0.013874268 m
  //  motor 0: segment 0 drum D = 0.027, d = 0.0025, pitch 0.006, ratio 25:
  //    helix = sqrt(0.006^2 + (pi * 0.0295)^2) = sqrt(0.000036 + 0.008589033) = 0.092871003 m per drum turn
  //    deg = dl * 360 * 25 / helix = -0.014347622 * 9000 / 0.092871003 = -1390.408 deg (= -24.267199 rad)
  //
  // Case B: joint 2 (pitch, beta_2 = 90 deg) at -30 deg.  cos 15 = 0.965925826, sin(-15) = -0.258819045.
  //  cable 0 (phi 0):   y = 0.040 cos(-90) = 0     dl = 2(0.015*0.965925826) - 0.030 = -0.001022225 m
  //  cable 1 (phi 120): y = 0.040 cos(30) = 0.034641016
  //                                                dl = 2(0.014488887 + 0.008965869) - 0.030 = +0.016909284 m
  //  cable 2 (phi 240): y = -0.034641016           dl = 2(0.014488887 - 0.008965869) - 0.030 = -0.018953735 m
  //  motor 1: deg = 0.016909284 * 9000 / 0.092871003 = 152.183558 / 0.092871003 = +1638.655 deg
  const sk::CableDrive drive(modelWithDiscOffset("0.015"));
  sk::JointVector q = sk::JointVector::Zero();
  q[0] = 20 * kDeg;
  sk::CableVector dl = drive.lengthChanges(q);
  EXPECT_NEAR(dl[0], -0.014347622, 1e-9);
  EXPECT_NEAR(dl[1], +0.006490160, 1e-9);
  EXPECT_NEAR(dl[3], -0.013874268, 1e-9);
  sk::CableVector motor = drive.jointsToMotorAngles(q);
  EXPECT_NEAR(motor[0] / kDeg, -1390.408, 1e-3);
  EXPECT_NEAR(motor[0], -24.267199, 1e-6);
  // Every cable crosses joint 1.
  for (int c = 0; c < sk::kNumCables; ++c) EXPECT_NE(dl[c], 0.0) << c;

  q.setZero();
  q[1] = -30 * kDeg;
  dl = drive.lengthChanges(q);
  EXPECT_NEAR(dl[0], -0.001022225, 1e-9);
  EXPECT_NEAR(dl[1], +0.016909284, 1e-9);
  EXPECT_NEAR(dl[2], -0.018953735, 1e-9);
  motor = drive.jointsToMotorAngles(q);
  EXPECT_NEAR(motor[1] / kDeg, 1638.655, 1e-3);
}

TEST(CableDrive, StraightArmLengthsAndCoupling) {
  const sk::ArmModel m = sk::loadArmModel(SNAKE_ARM_YAML);
  const sk::CableDrive drive(m);
  const double h = m.cable_drive.disc_offset;
  const sk::CableVector l0 = drive.cableLengths(sk::JointVector::Zero());
  for (int c = 0; c < sk::kNumCables; ++c) {
    // Straight arm: from joint 1 to the last joint crossed along x, plus h on either end.
    double spacing = 0.0;
    for (int j = 1; j < sk::CableDrive::lastJoint(c); ++j) spacing += m.dh[j].a;
    EXPECT_NEAR(l0[c], spacing + 2 * h, 1e-15) << c;
  }
  EXPECT_EQ(drive.jointsToMotorAngles(sk::JointVector::Zero()), sk::CableVector::Zero());
  // Joint 16 moves only segment 7's cables; joint 3 moves segments 1..7 but not segment 0's.
  sk::JointVector q = sk::JointVector::Zero();
  q[15] = 10 * kDeg;
  sk::CableVector dl = drive.lengthChanges(q);
  for (int c = 0; c < 21; ++c) EXPECT_EQ(dl[c], 0.0);
  for (int c = 21; c < 24; ++c) EXPECT_NE(dl[c], 0.0);
  q.setZero();
  q[2] = 10 * kDeg;
  dl = drive.lengthChanges(q);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(dl[c], 0.0);
  for (int c = 3; c < 24; ++c) EXPECT_NE(dl[c], 0.0);
  // Three cables 120 deg apart: their levers sum to 0, so their gaps at one joint sum to 6 h cos(theta/2).
  std::mt19937 rng(4);
  for (int n = 0; n < 20; ++n) {
    const sk::JointVector qr = randomJoints(rng);
    const sk::CableVector l = drive.cableLengths(qr);
    for (int s = 0; s < sk::kNumSegments; ++s) {
      double expected = 0.0;
      for (int j = 0; j < 2 * s + 2; ++j) expected += 6 * h * std::cos(qr[j] / 2);
      for (int j = 1; j < 2 * s + 2; ++j) expected += 3 * (m.dh[j].a - 2 * h);
      EXPECT_NEAR(l[3 * s] + l[3 * s + 1] + l[3 * s + 2], expected, 1e-14);
    }
  }
}

TEST(CableDrive, GapMatchesHolePositionsInDhFrames) {
  // Independent check of the closed form: place the holes in the D-H frames and measure the polyline.
  const sk::ArmModel m = modelWithDiscOffset("0.014");
  const sk::CableDrive drive(m);
  const double h = m.cable_drive.disc_offset, r = m.cable_drive.hole_radius;
  std::mt19937 rng(8);
  for (int n = 0; n < 50; ++n) {
    const sk::JointVector q = randomJoints(rng);
    // Frames of the links (no feed): f[j] = snake_link_j.
    std::array<Eigen::Isometry3d, sk::kNumJoints + 1> f;
    f[0] = Eigen::Isometry3d::Identity();
    for (int j = 1; j <= sk::kNumJoints; ++j) {
      const sk::DhRow& row = m.dh[j - 1];
      f[j] = f[j - 1] * Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX()) *
             Eigen::Translation3d(row.a, 0, 0) * Eigen::AngleAxisd(q[j - 1], Eigen::Vector3d::UnitZ());
    }
    const sk::CableVector lengths = drive.cableLengths(q);
    for (int c = 0; c < sk::kNumCables; ++c) {
      // The hole in snake_link_j's own coordinates: its angle phi around the arm, minus the link's twist beta_j.
      const double phi = drive.holeAngle(c);
      double length = 0.0, beta = 0.0;
      Eigen::Vector3d previous;
      for (int j = 1; j <= sk::CableDrive::lastJoint(c); ++j) {
        beta += m.dh[j - 1].alpha;
        const Eigen::Vector3d yz(0, r * std::cos(phi - beta), r * std::sin(phi - beta));
        // Proximal hole: fixed to link j-1, h before joint j's axis (F_j = f[j] without its rotation).
        const Eigen::Isometry3d fj0 = f[j] * Eigen::AngleAxisd(-q[j - 1], Eigen::Vector3d::UnitZ());
        const Eigen::Vector3d proximal = fj0 * (yz + Eigen::Vector3d(-h, 0, 0));
        const Eigen::Vector3d distal = f[j] * (yz + Eigen::Vector3d(h, 0, 0));
        if (j > 1) length += (proximal - previous).norm();  // rigid run inside link j-1
        length += (distal - proximal).norm();
        previous = distal;
      }
      EXPECT_NEAR(lengths[c], length, 1e-14) << "cable " << c;
    }
  }
}

TEST(CableDrive, JacobianMatchesFiniteDifferences) {
  const sk::CableDrive drive(sk::loadArmModel(SNAKE_ARM_YAML));
  std::mt19937 rng(5);
  const double step = 1e-6;
  for (int n = 0; n < 100; ++n) {
    const sk::JointVector q = randomJoints(rng);
    const sk::CableJacobian jac = drive.lengthJacobian(q);
    for (int j = 0; j < sk::kNumJoints; ++j) {
      sk::JointVector qp = q, qm = q;
      qp[j] += step;
      qm[j] -= step;
      const sk::CableVector fd = (drive.cableLengths(qp) - drive.cableLengths(qm)) / (2 * step);
      EXPECT_LT((fd - jac.col(j)).cwiseAbs().maxCoeff(), 1e-9);
    }
    // Block lower-triangular: cable of segment s ignores joints > 2s+2.
    for (int c = 0; c < sk::kNumCables; ++c) {
      for (int j = sk::CableDrive::lastJoint(c); j < sk::kNumJoints; ++j) EXPECT_EQ(jac(c, j), 0.0);
    }
  }
}

TEST(CableDrive, RoundTrip) {
  const sk::CableDrive drive(sk::loadArmModel(SNAKE_ARM_YAML));
  std::mt19937 rng(6);
  double worst = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const sk::JointVector q = randomJoints(rng);
    const sk::CableVector motors = drive.jointsToMotorAngles(q);
    sk::CableInverseInfo info;
    const sk::JointVector back = drive.motorAnglesToJoints(motors, sk::JointVector::Zero(), &info);
    ASSERT_TRUE(info.converged);
    EXPECT_LT(info.residual_rms, 1e-12);
    EXPECT_LE(info.iterations, 10);
    worst = std::max(worst, (back - q).cwiseAbs().maxCoeff());
    // Seeded with nearby joints it takes a few iterations only.
    const sk::JointVector near = q + sk::JointVector::Constant(0.5 * kDeg);
    EXPECT_LT((drive.motorAnglesToJoints(motors, near) - q).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_LE(worst, 1e-9);
  std::cout << "worst round-trip error " << worst << " rad\n";
}

TEST(CableDrive, MotorScaleFollowsSpecFormula) {
  const sk::ArmModel m = sk::loadArmModel(SNAKE_ARM_YAML);
  const sk::CableDrive drive(m);
  const sk::CableDriveParams& p = m.cable_drive;
  for (int s = 0; s < sk::kNumSegments; ++s) {
    // deg = dl * 360 * ratio / sqrt(pitch^2 + (pi (D + d))^2)  ->  rad per metre.
    const double deg_per_m =
        360.0 * p.gear_ratio[s] / std::sqrt(p.drum_pitch * p.drum_pitch +
                                            std::pow(M_PI * (p.drum_diameter[s] + p.cable_diameter), 2));
    EXPECT_NEAR(drive.motorAnglePerMetre(s), deg_per_m * kDeg, 1e-9);
  }
  std::mt19937 rng(9);
  const sk::JointVector q = randomJoints(rng);
  const sk::CableVector dl = drive.lengthChanges(q), motors = drive.jointsToMotorAngles(q);
  for (int c = 0; c < sk::kNumCables; ++c) EXPECT_NEAR(motors[c], dl[c] * drive.motorAnglePerMetre(c / 3), 1e-12);
}

TEST(CableDrive, InvalidInverseInputThrows) {
  const sk::CableDrive drive(sk::loadArmModel(SNAKE_ARM_YAML));
  sk::CableVector motors = sk::CableVector::Zero();
  motors[4] = NAN;
  EXPECT_THROW(drive.motorAnglesToJoints(motors), sk::CableDriveError);
  // Inconsistent motor angles (one cable slack by 5 mm): least squares still converges, with a residual.
  motors = drive.jointsToMotorAngles(sk::JointVector::Constant(5 * kDeg));
  motors[7] += 0.005 * drive.motorAnglePerMetre(2);
  sk::CableInverseInfo info;
  drive.motorAnglesToJoints(motors, sk::JointVector::Zero(), &info);
  EXPECT_TRUE(info.converged);
  EXPECT_GT(info.residual_rms, 1e-4);
}
