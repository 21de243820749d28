/**
 * @file mfmc.h
 * @brief MFMC (HDF5, University of Bristol, v2.0.0) reader and writer for FMC frames with the probe pose.
 *
 * Layout (dimensions in HDF5/C order): root TYPE="MFMC"; PROBE groups (CENTRE_FREQUENCY, ELEMENT_POSITION,
 * ELEMENT_MAJOR, ELEMENT_MINOR N_E x 3, ELEMENT_SHAPE); SEQUENCE groups (TIME_STEP, START_TIME,
 * SPECIMEN_VELOCITY = [shear, longitudinal]; MFMC_DATA N_F x N_A x N_T; TRANSMIT_LAW / RECEIVE_LAW N_A object
 * references to LAW groups (PROBE references, 1-based ELEMENT indices); PROBE_LIST; per placement
 * PROBE_POSITION, PROBE_X_DIRECTION, PROBE_Y_DIRECTION N_P x N_probes x 3; PROBE_PLACEMENT_INDEX N_F x N_A).
 * Groups are found by their TYPE attribute wherever they sit in the file (not by name or place), laws by the
 * object references of TRANSMIT_LAW / RECEIVE_LAW (each distinct reference resolved once), and the root's TYPE is
 * optional (MFMC 2.0.0b). The reader accepts scalar or (1,) datasets and attributes, numbers given as attributes
 * or datasets, integer or float element indices, fixed (null-terminated, null- or space-padded) or variable-length
 * strings, any numeric sample type, and full or half (N (N + 1) / 2 A-scans) matrix captures.
 *
 * Beside the MFMC groups the writer can keep the TFM images of the frames in a group USER_TFM (TYPE "USER_TFM",
 * which MFMC readers skip): IMAGE N_I x nz x nx float32 (amplitude, row = z, column = x in the probe frame),
 * attributes X0, Z0, DX, DZ (m), NX, NZ, VELOCITY (m/s), PATH, MODE; per image FRAME (0-based MFMC frame),
 * SCAN_POINT, STAMP (s since the epoch), POSE_VALID, PROBE_POSITION, PROBE_X_DIRECTION, PROBE_Y_DIRECTION
 * (N_I x 3), COUPLED and FRONT_WALL_DB (dB re full scale).
 */
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "snake_ut/fmc.h"
#include "snake_ut/models.h"
#include "snake_ut/tfm.h"

namespace snake_ut {

/** @brief An MFMC file cannot be opened, read or written, or does not follow the layout. */
class MfmcError : public std::runtime_error {
 public:
  /** @brief Builds the error. @param what description */
  explicit MfmcError(const std::string& what) : std::runtime_error(what) {}
};

using Vec3 = std::array<double, 3>;  ///< x, y, z (m, or unit direction)

/** @brief One PROBE group. */
struct MfmcProbe {
  std::string path;                    ///< HDF5 path of the group
  double centre_frequency = 0.0;       ///< Hz
  std::vector<Vec3> element_position;  ///< per element, probe frame (m)
  std::vector<Vec3> element_major;     ///< per element, half-length vector along the major axis (m)
  std::vector<Vec3> element_minor;     ///< per element, half-length vector along the minor axis (m)
  std::vector<double> element_shape;   ///< per element (1: rectangular)
};

/** @brief One LAW group: the elements (1-based, one probe index each) it fires or listens with. */
struct MfmcLaw {
  std::string path;            ///< HDF5 path of the group
  std::vector<int> probe;      ///< index into MfmcFile::probes() per entry
  std::vector<int> element;    ///< 1-based element index per entry
  std::vector<double> delay;   ///< s, optional (empty when absent)
  std::vector<double> weight;  ///< optional (empty when absent)
};

/** @brief One probe placement of a frame: position and the probe's x and y directions (m, unit vectors). */
struct ProbePose {
  Vec3 position{{0, 0, 0}};     ///< m
  Vec3 x_direction{{1, 0, 0}};  ///< along the element row
  Vec3 y_direction{{0, 1, 0}};  ///< across the row
};

/** @brief How a sequence's A-scans form a (transmitter, receiver) matrix. */
enum class FmcMatrix {
  kNone,  ///< not FMC (a law with several elements, pairs missing or repeated, several probes)
  kFull,  ///< all N x N pairs, each once
  kHalf,  ///< each unordered pair {i, j} once (N (N + 1) / 2 A-scans): h_ji = h_ij by reciprocity
};

/** @brief The FMC layout of a sequence, decided from its laws alone (no sample is read). */
struct MfmcFmcLayout {
  FmcMatrix matrix = FmcMatrix::kNone;     ///< full, half or none
  int elements = 0;                        ///< N (highest element index named)
  std::string reason;                      ///< why it is not FMC (kNone)
  std::vector<std::pair<int, int>> pairs;  ///< per A-scan, 0-based (transmitter, receiver); empty for kNone
  /** @brief One line for a summary: "full matrix (64 x 64 A-scans)", "half matrix (...)", "not FMC: why". */
  std::string describe() const;
};

/** @brief One SEQUENCE group. */
struct MfmcSequence {
  std::string path;                                ///< HDF5 path of the group
  double time_step = 0.0;                          ///< s
  double start_time = 0.0;                         ///< s
  double shear_velocity = 0.0;                     ///< m/s
  double longitudinal_velocity = 0;                ///< m/s
  int frames = 0, ascans = 0, samples = 0;         ///< MFMC_DATA dimensions N_F, N_A, N_T
  std::vector<MfmcLaw> laws;                       ///< LAW groups of the sequence
  std::vector<int> transmit_law;                   ///< per A-scan, index into laws
  std::vector<int> receive_law;                    ///< per A-scan, index into laws
  std::vector<int> probe_list;                     ///< indices into MfmcFile::probes()
  std::vector<std::vector<ProbePose>> placements;  ///< [placement][probe in probe_list]
  std::vector<int> placement_index;                ///< N_F x N_A, 0-based placement per A-scan (empty when absent)
  MfmcFmcLayout fmc;                               ///< the FMC layout of its laws
};

/** @brief What goes with a TFM image in the USER_TFM group (grid, path and mode are per file). */
struct MfmcImageRecord {
  int frame = -1;                ///< 0-based MFMC frame the image was formed from (-1: none)
  std::uint32_t scan_point = 0;  ///< scan point index
  double stamp = 0.0;            ///< s since the epoch, acquisition time
  bool pose_valid = false;       ///< false: the pose was unknown (stored as zeros)
  ProbePose pose;                ///< probe pose in the run's reference frame
  bool coupled = false;          ///< front-wall gate result
  double front_wall_db = 0.0;    ///< dB re full scale
};

/** @brief Read access to an MFMC file. */
class MfmcReader {
 public:
  /** @brief Opens and indexes the file (throws MfmcError). @param path file name */
  explicit MfmcReader(const std::string& path);
  ~MfmcReader();
  MfmcReader(const MfmcReader&) = delete;
  MfmcReader& operator=(const MfmcReader&) = delete;

  /** @brief VERSION attribute ("" when absent). */
  const std::string& version() const { return version_; }
  /** @brief PROBE groups. */
  const std::vector<MfmcProbe>& probes() const { return probes_; }
  /** @brief SEQUENCE groups. */
  const std::vector<MfmcSequence>& sequences() const { return sequences_; }
  /** @brief Samples of one frame, N_A x N_T, as float. @param sequence index @param frame 0-based */
  std::vector<float> readFrame(int sequence, int frame) const;
  /** @brief The FMC layout of a sequence (throws MfmcError for a bad index). @param sequence index */
  const MfmcFmcLayout& fmcLayout(int sequence) const;
  /**
   * @brief One frame as an N x N FMC when every A-scan's laws name one element of one probe and the A-scans hold
   *        either all N x N (transmitter, receiver) pairs or, a half matrix, each unordered pair once (the missing
   *        h_ji is a copy of h_ij, by reciprocity); throws MfmcError naming why otherwise.
   * @param sequence index @param frame 0-based @param pose placement of the first A-scan's probe (optional)
   */
  FmcData readFmc(int sequence, int frame, ProbePose* pose = nullptr) const;
  /** @brief Images in the USER_TFM group (0 when absent). */
  int images() const { return images_; }
  /** @brief One stored TFM image with its record. @param index 0-based @param record filled when not null */
  TfmImage readImage(int index, MfmcImageRecord* record = nullptr) const;

 private:
  std::int64_t file_;
  int images_ = 0;
  std::string image_group_;  ///< path of the USER_TFM group ("" when absent)
  std::string version_;
  std::vector<MfmcProbe> probes_;
  std::vector<MfmcSequence> sequences_;
};

/** @brief Writes one probe and one FMC sequence, appending frames with their probe pose. */
class MfmcWriter {
 public:
  /**
   * @brief Creates (truncates) the file, writes the probe and the sequence's laws.
   * @param path file name @param setup probe (element positions in the probe frame: x along the row, z down)
   * @param sampling_rate Hz @param start_time s @param samples per A-scan @param format int16 or float samples
   */
  MfmcWriter(const std::string& path, const AcousticSetup& setup, double sampling_rate, double start_time, int samples,
             SampleFormat format);
  ~MfmcWriter();
  MfmcWriter(const MfmcWriter&) = delete;
  MfmcWriter& operator=(const MfmcWriter&) = delete;

  /** @brief Appends a frame (must match the sizes, rate, start time and format). @param fmc data @param pose probe pose
   */
  void append(const FmcData& fmc, const ProbePose& pose);
  /** @brief Frames written so far. */
  int frames() const { return frames_; }
  /**
   * @brief Appends a TFM image to the USER_TFM group (created at the first image; the grid, velocity, path and
   *        mode of later images must match it). @param image amplitude image @param record its metadata
   * @param velocity part velocity used (m/s) @param path "contact", "wedge" or "immersion" @param mode e.g. "LL"
   */
  void appendImage(const TfmImage& image, const MfmcImageRecord& record, double velocity, const std::string& path,
                   const std::string& mode);
  /** @brief Images written so far. */
  int images() const { return images_; }
  /** @brief Flushes and closes (also done by the destructor). */
  void close();

 private:
  std::int64_t file_;
  std::int64_t sequence_;
  int elements_, samples_, frames_ = 0, images_ = 0;
  ImagingGrid image_grid_;
  double image_velocity_ = 0.0;
  double sampling_rate_, start_time_;
  SampleFormat format_;
  double int16_scale_ = 0.0;
};

}  // namespace snake_ut
