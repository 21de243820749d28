/**
 * @file hand_eye.h
 * @brief Hand-eye check: the camera mounting (tool0_T_optical) estimated from the views' registered camera poses
 *        against the arm's FK tool poses (OpenCV cv::calibrateHandEye, AX = XB on the relative motions, so the
 *        model's unknown placement in the world cancels), its distance from the nominal mounting, and the
 *        calibration file the nodes load.
 */
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace snake_vision {

/** @brief The estimate. */
struct HandEyeResult {
  Eigen::Isometry3d tool_T_camera = Eigen::Isometry3d::Identity();  ///< estimated mounting (tool0_T_optical)
  double translation_from_nominal = 0.0;                            ///< m
  double angle_from_nominal = 0.0;                                  ///< rad
  double residual_translation_rms = 0.0;          ///< m, spread of world_T_model over the views with this mounting
  double residual_angle_rms = 0.0;                ///< rad, likewise
  double nominal_residual_translation_rms = 0.0;  ///< m, the same spread with the nominal mounting
  int poses = 0;                                  ///< pose pairs used
};

/**
 * @brief Estimates the mounting (Park-Martin's method of cv::calibrateHandEye).
 * @param world_T_tool FK tool poses of the views
 * @param model_T_camera registered camera poses (optical frame) in the model's frame, same order
 * @param nominal the nominal mounting
 * @throws std::invalid_argument with fewer than 3 pairs, sizes that differ, or motions too small to tell
 */
HandEyeResult estimateHandEye(const std::vector<Eigen::Isometry3d>& world_T_tool,
                              const std::vector<Eigen::Isometry3d>& model_T_camera, const Eigen::Isometry3d& nominal);

/**
 * @brief Writes a calibration file: `hand_eye: {parent: tool0, child: ..., xyz: [...], quaternion_xyzw: [...]}`
 *        with the figures of the estimate as comments. @throws std::runtime_error when it cannot be written
 */
void writeHandEyeFile(const std::string& path, const HandEyeResult& result, const std::string& child_frame);

/** @brief Reads the mounting of a calibration file. @throws snake_common::OptionsError naming file and key */
Eigen::Isometry3d readHandEyeFile(const std::string& path);

}  // namespace snake_vision
