/**
 * @file conversions.h
 * @brief Every ROS <-> core conversion of the ut_imaging node (header-only: the core library never sees ROS).
 */
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <snake_msgs/FmcFrameInfo.h>
#include <snake_msgs/TfmImageInfo.h>

#include <cstring>

#include "snake_ut/acquisition_workflow.h"

namespace snake_ut {

/** @brief sensor_msgs/Image 32FC1 of the amplitude: row = z (nz rows), column = x (nx columns).
 *  @param image TFM image @param header stamp = acquisition, frame_id = probe */
inline sensor_msgs::Image toAmplitudeImage(const TfmImage& image, const std_msgs::Header& header) {
  sensor_msgs::Image m;
  m.header = header;
  m.height = static_cast<std::uint32_t>(image.grid.nz);
  m.width = static_cast<std::uint32_t>(image.grid.nx);
  m.encoding = sensor_msgs::image_encodings::TYPE_32FC1;
  m.is_bigendian = 0;
  m.step = m.width * sizeof(float);
  m.data.resize(static_cast<std::size_t>(m.step) * m.height);
  std::memcpy(m.data.data(), image.amplitude.data(), m.data.size());
  return m;
}

/** @brief sensor_msgs/Image mono8 of the dB view (toDecibelView). @param view bytes @param grid its grid
 *  @param header as the amplitude image */
inline sensor_msgs::Image toDecibelImage(const std::vector<std::uint8_t>& view, const ImagingGrid& grid,
                                         const std_msgs::Header& header) {
  sensor_msgs::Image m;
  m.header = header;
  m.height = static_cast<std::uint32_t>(grid.nz);
  m.width = static_cast<std::uint32_t>(grid.nx);
  m.encoding = sensor_msgs::image_encodings::MONO8;
  m.step = m.width;
  m.data = view;
  return m;
}

/** @brief The probe pose of a transform reference <- probe (tf2's answer). @param t transform */
inline StampedProbePose toStampedProbePose(const geometry_msgs::TransformStamped& t) {
  StampedProbePose p;
  p.valid = true;
  p.frame = t.header.frame_id;
  p.position = {{t.transform.translation.x, t.transform.translation.y, t.transform.translation.z}};
  p.orientation = {{t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w}};
  return p;
}

/** @brief The pose for the messages; an unknown one is flagged by an empty frame_id and an all-zero (invalid)
 *  quaternion. @param p pose @param stamp acquisition stamp */
inline geometry_msgs::PoseStamped toPoseStamped(const StampedProbePose& p, const ros::Time& stamp) {
  geometry_msgs::PoseStamped m;
  m.header.stamp = stamp;
  m.pose.orientation.w = 0.0;
  if (!p.valid) return m;
  m.header.frame_id = p.frame;
  m.pose.position.x = p.position[0];
  m.pose.position.y = p.position[1];
  m.pose.position.z = p.position[2];
  m.pose.orientation.x = p.orientation[0];
  m.pose.orientation.y = p.orientation[1];
  m.pose.orientation.z = p.orientation[2];
  m.pose.orientation.w = p.orientation[3];
  return m;
}

/** @brief Metadata of a formed frame. @param r result @param setup acoustics @param header stamp + probe frame
 *  @param frame_index instrument frame @param scan_point caller's index @param pose probe pose (maybe invalid) */
inline snake_msgs::TfmImageInfo toTfmImageInfo(const ImagingResult& r, const AcousticSetup& setup,
                                               const std_msgs::Header& header, std::uint32_t frame_index,
                                               std::uint32_t scan_point, const geometry_msgs::PoseStamped& pose) {
  snake_msgs::TfmImageInfo m;
  m.header = header;
  m.frame_index = frame_index;
  m.scan_point_index = scan_point;
  m.x0 = r.image.grid.x_min;
  m.z0 = r.image.grid.z_min;
  m.dx = r.image.grid.dx();
  m.dz = r.image.grid.dz();
  m.nx = static_cast<std::uint32_t>(r.image.grid.nx);
  m.nz = static_cast<std::uint32_t>(r.image.grid.nz);
  m.velocity = setup.partVelocity();
  m.mode = modeString(setup.mode);
  m.path = toString(setup.couplant.type);
  m.coupled = r.gate.coupled;
  m.front_wall_amplitude = r.gate.front_wall_db;
  m.peak_amplitude = r.peak.value;
  m.probe_pose = pose;
  return m;
}

/** @brief Metadata of an FMC frame. @param fmc frame @param header stamp + probe frame @param frame_index
 *  instrument frame @param scan_point caller's index @param pose probe pose (maybe invalid) */
inline snake_msgs::FmcFrameInfo toFmcFrameInfo(const FmcData& fmc, const std_msgs::Header& header,
                                               std::uint32_t frame_index, std::uint32_t scan_point,
                                               const geometry_msgs::PoseStamped& pose) {
  snake_msgs::FmcFrameInfo m;
  m.header = header;
  m.frame_index = frame_index;
  m.scan_point_index = scan_point;
  m.n_tx = static_cast<std::uint16_t>(fmc.txCount());
  m.n_rx = static_cast<std::uint16_t>(fmc.rxCount());
  m.n_samples = static_cast<std::uint32_t>(fmc.sampleCount());
  m.sampling_rate = fmc.samplingRate();
  m.start_time = fmc.startTime();
  m.sample_type = fmc.format() == SampleFormat::kInt16 ? "int16" : "float32";
  m.probe_pose = pose;
  return m;
}

}  // namespace snake_ut
