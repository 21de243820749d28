/**
 * @file analysis.h
 * @brief From the TFM images of an inspection (with their probe poses) to its results: volume, defect list,
 *        C-scan, B-scans per scan line, coverage of the region, defects.json and the HTML report; and the stored
 *        inspection folder it all comes back from (inspection_offline).
 *
 * Inspection folder (written by the mission, read back by inspection_offline):
 * - `*.mfmc`: one MFMC file (snake_ut's storage: every FMC frame with its probe pose in the specimen frame, the TFM
 *   images beside them in USER_TFM with pose, scan point and the coupling gate's result);
 * - `analysis.yaml`: the AnalysisOptions the mission analysed with (config/inspection_analysis.yaml's layout);
 * - `tfm.yaml`, `probe.yaml` (optional): the TFM setup the images were formed with (for re-forming them with other
 *   TFM settings);
 * - `timing.yaml` (optional): the mission's stages and their wall time (s), shown in the report;
 * - written by the analysis: `defects.json`, `report.html`, `cscan.png`, `coverage.png`, `bscan_line<N>.png`.
 *
 * The online results and the offline ones come from the same analyse() on the same images and poses (the images
 * are stored as the float32 they were formed in, the poses as doubles), so the same options give the same bytes.
 */
#pragma once

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <snake_common/options.h>
#include <snake_ut/mfmc.h>
#include <snake_ut/tfm.h>

#include "snake_inspection/defects.h"
#include "snake_inspection/figures.h"
#include "snake_inspection/volume.h"

namespace snake_inspection {

/** @brief Everything the analysis is set with (config/inspection_analysis.yaml, map `analysis:`). */
struct AnalysisOptions {
  double voxel = 0.5e-3;                        ///< `volume.voxel` (m)
  Compounding compounding = Compounding::kMax;  ///< `volume.compounding`: max | mean
  /// `volume.elevation_half_width` (m): each pixel also fills the voxels this far along the probe y; < 0 (-1): half
  /// the median distance between consecutive frames of a line (the slab each frame stands for)
  double elevation_half_width = -1.0;
  double depth_min = 2.0e-3;   ///< `volume.depth: [min, max]` (m below the front surface): the volume's depth range:
  double depth_max = 18.0e-3;  ///< the front-wall echo and the back wall stay outside it
  /// `volume.pipe_outer_radius` (m): > 0: the specimen is a pipe of this outer radius whose axis is the specimen x
  /// through the origin, and the volume is unrolled round it (VolumeShape: x, arc at the outer surface, depth);
  /// 0: a plate, the specimen frame's z is the depth
  double pipe_outer_radius = 0.0;
  bool has_region = false;            ///< `region:` given; else the frames' footprint
  double region_x[2] = {0, 0};        ///< `region.x: [min, max]` (m, the volume's coordinates: a pipe's are unrolled)
  double region_y[2] = {0, 0};        ///< `region.y: [min, max]`
  DetectionOptions detection;         ///< `detection:`
  double dynamic_range_db = 30.0;     ///< `report.dynamic_range_db`: figures' colour scale
  double bscan_half_width = -1.0;     ///< `report.bscan_half_width` (m) across a line; < 0: the images' half width
  std::string frame_id = "specimen";  ///< `frame_id`: the specimen frame's name written with the results
  std::string title = "Inspection report";  ///< `report.title`

  /** @brief Throws snake_common::OptionsError naming the first invalid key. */
  void validate() const;
};

/** @brief AnalysisOptions of an `analysis:` map (every key optional). @param map reader of the map */
AnalysisOptions loadAnalysisOptions(const snake_common::OptionsReader& map);
/** @brief The `analysis:` map of a YAML file (its finish() is called). @param path file */
AnalysisOptions loadAnalysisFile(const std::string& path);
/** @brief The same options as YAML text that loadAnalysisOptions() reads back to equal values. */
std::string analysisYaml(const AnalysisOptions& options);

/** @brief One frame's image with its record (pose, scan point, coupling). */
struct FrameImage {
  snake_ut::TfmImage image;          ///< amplitude
  snake_ut::MfmcImageRecord record;  ///< frame, pose, coupled
};

/** @brief A scan line found in the frame sequence. */
struct ScanLine {
  int index = 0;                          ///< 0-based, in acquisition order
  int first = 0, last = 0;                ///< positions in the frame list (inclusive)
  Vec3 start{{0, 0, 0}}, end{{0, 0, 0}};  ///< probe positions of its first and last frame (volume coordinates)
};

/**
 * @brief Splits the frames (in acquisition order, pose known) into lines: a new line starts where the step from the
 *        previous frame turns by more than 30 degrees from the line's direction or exceeds three times the median
 *        step. Frames without a valid pose and uncoupled frames (the probe may stand off the line: lifted, tilted)
 *        are skipped; a line's first and last frames are coupled ones. In the volume's coordinates of @p shape.
 */
std::vector<ScanLine> findScanLines(const std::vector<FrameImage>& frames, const VolumeShape& shape = {});

/** @brief Coverage of the region in C-scan cells. */
struct CoverageSummary {
  CoverageMap map;      ///< per cell
  int cells = 0;        ///< inside the region
  int scanned = 0;      ///< reached by a coupled frame
  int uncoupled = 0;    ///< reached only by uncoupled frames
  int not_reached = 0;  ///< reached by no frame
  double percent(int n) const { return cells > 0 ? 100.0 * n / cells : 0.0; }
};

/** @brief Everything analyse() found. */
struct AnalysisResult {
  Volume volume;                                                                      ///< compounded coupled frames
  DetectionResult detection;                                                          ///< defects (with their frames)
  Map2 cscan;                                                                         ///< over the whole volume
  std::vector<ScanLine> lines;                                                        ///< scan lines found
  std::vector<Map2> bscans;                                                           ///< one per line (same order)
  CoverageSummary coverage;                                                           ///< of the region
  double elevation_half_width = 0;                                                    ///< m, the splat used
  double bscan_half_width = 0;                                                        ///< m
  int frames = 0, frames_coupled = 0, frames_uncoupled = 0, frames_without_pose = 0;  ///< counts
  std::vector<std::pair<std::string, double>> timing;                                 ///< analysis stages (s), in order
};

/** @brief Volume, defects, C-/B-scans and coverage of @p frames (throws std::invalid_argument when no frame has a
 *  pose). @param frames images in acquisition order @param options analysis settings */
AnalysisResult analyse(const std::vector<FrameImage>& frames, const AnalysisOptions& options);

/** @brief What the report adds besides the analysis (settings and timing of the mission). */
struct ReportContext {
  std::vector<std::pair<std::string, std::string>> settings;   ///< shown as a table (key, value)
  std::vector<std::pair<std::string, double>> mission_timing;  ///< stage, s
  std::string source;                                          ///< e.g. the MFMC file's name
};

/**
 * @brief Writes defects.json, cscan.png, coverage.png, bscan_line<N>.png and report.html into @p folder (which
 *        exists). Throws std::runtime_error when a file cannot be written. @return the report's path
 */
std::string writeResults(const std::string& folder, const AnalysisResult& result, const AnalysisOptions& options,
                         const ReportContext& context);

/** @brief The single *.mfmc file in @p folder (std::runtime_error when none or several). */
std::string findMfmcFile(const std::string& folder);

/** @brief Every stored TFM image of an MFMC file with its record (MfmcError when it holds none). @param path file
 *  @param grid receives the images' grid (optional) */
std::vector<FrameImage> readStoredImages(const std::string& path, snake_ut::ImagingGrid* grid = nullptr);

/**
 * @brief The images formed again from the stored FMC frames with another TFM configuration: for each stored image
 *        record, its frame's FMC through snake_ut::TfmEngine (the records are kept).
 * @param path MFMC file @param config TFM options and acoustic setup @param stored the stored images' records
 */
std::vector<FrameImage> reformImages(const std::string& path, const snake_ut::TfmConfig& config,
                                     const std::vector<FrameImage>& stored);

/** @brief A rigid transform p' = rotation p + translation (rotation row-major). */
struct RigidTransform {
  std::array<double, 9> rotation{{1, 0, 0, 0, 1, 0, 0, 0, 1}};  ///< row-major 3 x 3
  std::array<double, 3> translation{{0, 0, 0}};                 ///< m
};

/** @brief Re-expresses every pose in another frame (the stored reference frame -> the specimen frame).
 *  @param frames images to update @param t transform from the poses' frame to the new one */
void transformPoses(std::vector<FrameImage>* frames, const RigidTransform& t);

/**
 * @brief `reference_to_specimen.yaml` of a folder (`rotation: [9 numbers, row-major]`, `translation: [x, y, z]`):
 *        the transform from the frame ut_imaging stored the poses in to the specimen frame, written by the mission
 *        when the two differ. @return false when the file is absent (the poses are in the specimen frame already)
 */
bool readReferenceToSpecimen(const std::string& folder, RigidTransform* t);
/** @brief Writes it (see readReferenceToSpecimen()); throws std::runtime_error when it cannot. */
void writeReferenceToSpecimen(const std::string& folder, const RigidTransform& t);

/** @brief `timing.yaml` of a folder (stage: seconds, in file order); empty when absent. @param folder path */
std::vector<std::pair<std::string, double>> readTiming(const std::string& folder);

}  // namespace snake_inspection
