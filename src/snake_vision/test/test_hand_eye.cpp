// Hand-eye on synthetic poses: tool poses of an arm, a true mounting 4 mm / 1 deg off the nominal one, camera poses
// in an arbitrary model frame (with registration noise); the estimate recovers the true mounting and its distance
// from the nominal; the calibration file round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "snake_vision/hand_eye.h"
#include "snake_vision/registration.h"
#include "test_geometry.h"

namespace snake_vision {
namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& t, const Eigen::Vector3d& rotvec) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  if (rotvec.norm() > 0) p.linear() = Eigen::AngleAxisd(rotvec.norm(), rotvec.normalized()).toRotationMatrix();
  p.translation() = t;
  return p;
}

TEST(HandEye, RecoversTheMounting) {
  const Eigen::Isometry3d nominal = pose({-0.010, 0.0, 0.075}, {0.0, 0.21, 0.0});
  const Eigen::Isometry3d truth = nominal * pose({0.003, -0.002, 0.0015}, {0.01, -0.012, 0.008});
  const Eigen::Isometry3d world_T_model = pose({1.8, 0.02, 1.0}, {0.3, -0.2, 0.1});
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Isometry3d> tool, cam;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Isometry3d t =
        pose({1.3 + 0.05 * n(rng), 0.1 * n(rng), 1.0 + 0.1 * n(rng)}, {0.25 * n(rng), 0.25 * n(rng), 0.25 * n(rng)});
    tool.push_back(t);
    // Registration noise 0.2 mm / 0.02 deg.
    const Eigen::Isometry3d noise =
        pose(0.0002 * Eigen::Vector3d(n(rng), n(rng), n(rng)), 0.00035 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    cam.push_back(world_T_model.inverse() * t * truth * noise);
  }
  const HandEyeResult r = estimateHandEye(tool, cam, nominal);
  const auto e = poseDifference(r.tool_T_camera, truth);
  const auto d = poseDifference(truth, nominal);
  std::printf(
      "[ figures  ] hand-eye: error %.3f mm / %.3f deg; from nominal %.2f mm / %.2f deg (true %.2f / %.2f); "
      "spread %.3f mm (nominal %.3f mm)\n",
      e.first * 1e3, test::deg(e.second), r.translation_from_nominal * 1e3, test::deg(r.angle_from_nominal),
      d.first * 1e3, test::deg(d.second), r.residual_translation_rms * 1e3, r.nominal_residual_translation_rms * 1e3);
  EXPECT_LT(e.first, 0.0008);
  EXPECT_LT(test::deg(e.second), 0.1);
  EXPECT_NEAR(r.translation_from_nominal, d.first, 0.0008);
  EXPECT_LT(r.residual_translation_rms, r.nominal_residual_translation_rms);

  const std::string path =
      (std::filesystem::temp_directory_path() / ("snake_hand_eye_" + std::to_string(::getpid()) + ".yaml")).string();
  writeHandEyeFile(path, r, "camera_depth_optical_frame");
  const Eigen::Isometry3d back = readHandEyeFile(path);
  EXPECT_TRUE(back.isApprox(r.tool_T_camera, 1e-7));
  std::filesystem::remove(path);
}

TEST(HandEye, TooFewOrStillPosesAreRefused) {
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  EXPECT_THROW(estimateHandEye({id, id}, {id, id}, id), std::invalid_argument);
  EXPECT_THROW(estimateHandEye({id, id, id}, {id, id}, id), std::invalid_argument);
  EXPECT_THROW(estimateHandEye({id, id, id}, {id, id, id}, id), std::invalid_argument);
}

}  // namespace
}  // namespace snake_vision
