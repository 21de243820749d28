/**
 * @file defects.h
 * @brief Defect extraction from a compounded volume: threshold against the noise floor and a dB threshold, 3-D
 *        connected components, per defect position, -6 dB extent, peak dB and the frames that saw it; defects.json.
 *
 * Decibels are re the reference amplitude: DetectionOptions::reference_amplitude when > 0, else the volume's
 * maximum (then the strongest reflector reads 0 dB).
 * 1. Noise floor: the noise_percentile-th percentile of the scanned voxels' amplitudes (most of a part is sound).
 * 2. A voxel is a detection when it reaches the detection level max(reference x 10^(threshold_db / 20), noise floor
 *    x 10^(snr_db / 20)).
 * 3. Components: voxels reaching half the detection level (-6 dB below it, so that each defect's -6 dB outline
 *    lies inside its component) joined with their 26 neighbours; a component is a defect when its peak reaches the
 *    detection level and it has at least min_voxels voxels.
 * 4. Per defect: peak amplitude and voxel; -6 dB set = its voxels within 6 dB of its peak; position = the
 *    amplitude-weighted centroid of that set; extent per axis = the distance between the outermost crossings of half
 *    the peak (linear interpolation between voxel centres) on the profile of the component's largest amplitude per
 *    slice along that axis.
 * 5. One defect seen on several lines (or split by a weak voxel): defects whose -6 dB boxes come within
 *    merge_distance of each other are merged (repeatedly, so chains merge) and measured again as one.
 */
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <snake_common/options.h>

#include "snake_inspection/volume.h"

namespace snake_inspection {

/** @brief Detection settings (YAML map `detection:`). */
struct DetectionOptions {
  double threshold_db = -20.0;     ///< detection level re the reference (dB, < 0)
  double reference_amplitude = 0;  ///< > 0: fixed 0 dB amplitude (TFM units); 0: the volume's maximum
  double snr_db = 12.0;            ///< detection level also at least this far above the noise floor (dB, >= 0)
  double noise_percentile = 50.0;  ///< percentile of the scanned voxels taken as the noise floor (0..100)
  int min_voxels = 3;              ///< smaller components are dropped (isolated noise)
  double merge_distance = 1.0e-3;  ///< m: defects whose -6 dB boxes come this close are one defect

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "detection") const;
};

/** @brief DetectionOptions from a `detection:` map (every key optional). @param map reader of the map */
DetectionOptions loadDetectionOptions(const snake_common::OptionsReader& map);

/** @brief One defect found in the volume. */
struct DetectedDefect {
  int id = 0;                     ///< 1-based, in order of decreasing peak
  Vec3 position{{0, 0, 0}};       ///< m, specimen frame: weighted centroid of the -6 dB set
  Vec3 extent{{0, 0, 0}};         ///< m, -6 dB drop length along x, y, z
  Vec3 box_min{{0, 0, 0}};        ///< m, -6 dB box (voxel centres) lower corner
  Vec3 box_max{{0, 0, 0}};        ///< m, upper corner
  Vec3 peak_position{{0, 0, 0}};  ///< m, centre of the peak voxel
  double peak_amplitude = 0;      ///< TFM units
  double peak_db = 0;             ///< dB re the reference amplitude
  int voxels = 0;                 ///< voxels of its component(s)
  int merged = 1;                 ///< components merged into it
  std::vector<int> frames;        ///< frames (0-based MFMC frame indices) that saw it, ascending
};

/** @brief What extractDefects() found, with the levels it used. */
struct DetectionResult {
  std::vector<DetectedDefect> defects;  ///< by decreasing peak
  double reference_amplitude = 0;       ///< the 0 dB amplitude used
  double noise_floor = 0;               ///< amplitude (TFM units)
  double noise_floor_db = 0;            ///< re the reference
  double detection_level = 0;           ///< amplitude a defect's peak must reach
  double detection_level_db = 0;        ///< re the reference
  std::size_t scanned_voxels = 0;       ///< voxels with data
};

/** @brief Finds the defects in @p volume (see the file comment). @param volume compounded volume
 *  @param options detection settings (validated here) */
DetectionResult extractDefects(const Volume& volume, const DetectionOptions& options);

/**
 * @brief Adds @p frame to every defect that this frame's image saw: one of its pixels at or above half the defect's
 *        peak lands inside the defect's -6 dB box grown by one voxel. Call once per frame, in frame order.
 * @param result defects to update @param grid the volume's grid @param image TFM image @param pose its probe pose
 * @param frame frame index to record
 */
void attributeFrame(DetectionResult* result, const VolumeGrid& grid, const snake_ut::TfmImage& image,
                    const snake_ut::ProbePose& pose, int frame);

/** @brief 20 log10(a / reference) (-200 for a <= 0). */
double toDb(double amplitude, double reference);

/**
 * @brief defects.json: {"reference_amplitude", "noise_floor_db", "detection_level_db", "defects": [{"id",
 *        "position_m": [x, y, z], "extent_m": [x, y, z], "peak_db", "peak_amplitude", "peak_position_m",
 *        "box_min_m", "box_max_m", "voxels", "merged", "frames": [...]}, ...]}; numbers in a fixed format so the
 *        same result writes the same bytes. position_m and peak_position_m are in the specimen frame; extent_m and the
 *        box in the volume's coordinates (@p shape: a plate's are the specimen frame's, a pipe's are unrolled: along
 *        the axis, round it at the outer surface, depth), said in "coordinates".
 * @param result defects (in the volume's coordinates) @param frame_id name of the specimen frame written beside them
 * @param shape the volume's coordinates
 */
std::string defectsJson(const DetectionResult& result, const std::string& frame_id, const VolumeShape& shape = {});

}  // namespace snake_inspection
