// Defect extraction and sizing on synthetic volumes with known defects: position, -6 dB size, peak dB, merging of one
// defect seen on several lines, the noise floor, defects.json.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "snake_inspection/defects.h"

namespace si = snake_inspection;

namespace {

/** A volume of noise (uniform 0..noise) with Gaussian blobs; each blob: centre, -6 dB full widths, amplitude. */
struct Blob {
  si::Vec3 centre;
  si::Vec3 width;  // -6 dB full width per axis
  double amplitude;
};

si::Volume makeVolume(const std::vector<Blob>& blobs, double noise, double voxel = 0.25e-3) {
  si::Volume v;
  v.grid = si::VolumeGrid::covering({-0.02, -0.01, 0.001}, {0.02, 0.01, 0.019}, voxel);
  v.value.assign(v.grid.size(), 0.0f);
  v.hits.assign(v.grid.size(), 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, noise);
  for (int iz = 0; iz < v.grid.nz; ++iz)
    for (int iy = 0; iy < v.grid.ny; ++iy)
      for (int ix = 0; ix < v.grid.nx; ++ix) {
        const si::Vec3 p = v.grid.centre(ix, iy, iz);
        double a = u(rng);
        for (const Blob& b : blobs) {
          double e = 0.0;
          for (int k = 0; k < 3; ++k) {
            const double s = b.width[k] / (2.0 * std::sqrt(2.0 * std::log(2.0)));  // FWHM -> sigma
            e += std::pow(p[k] - b.centre[k], 2) / (2 * s * s);
          }
          a = std::max(a, b.amplitude * std::exp(-e));
        }
        v.value[v.grid.index(ix, iy, iz)] = static_cast<float>(a);
      }
  return v;
}

}  // namespace

TEST(Defects, PositionAndMinus6dBSizeOfKnownBlobs) {
  const std::vector<Blob> blobs = {
      {{-0.010, 0.002, 0.010}, {0.008, 0.0015, 0.001}, 1.0},   // an SDH 8 mm long along x
      {{0.008, -0.004, 0.006}, {0.002, 0.002, 0.0012}, 0.25},  // a small reflector, -12 dB
  };
  const si::Volume v = makeVolume(blobs, 0.01);
  si::DetectionOptions o;
  o.threshold_db = -20.0;
  const si::DetectionResult r = si::extractDefects(v, o);
  ASSERT_EQ(r.defects.size(), 2u);
  EXPECT_NEAR(r.reference_amplitude, 1.0, 1e-3);
  EXPECT_NEAR(r.noise_floor, 0.005, 0.001);  // the median of uniform 0..0.01
  for (std::size_t k = 0; k < 2; ++k) {
    const si::DetectedDefect& d = r.defects[k];
    EXPECT_EQ(d.id, static_cast<int>(k) + 1);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(d.position[a], blobs[k].centre[a], 0.1e-3) << "defect " << k << " axis " << a;
      EXPECT_NEAR(d.extent[a], blobs[k].width[a], 0.1e-3) << "defect " << k << " axis " << a;
    }
    EXPECT_EQ(d.merged, 1);
  }
  EXPECT_NEAR(r.defects[0].peak_db, 0.0, 0.1);
  EXPECT_NEAR(r.defects[1].peak_db, -12.04, 0.3);
}

TEST(Defects, DetectionLevelAndNoiseFloor) {
  const std::vector<Blob> blobs = {{{0.0, 0.0, 0.010}, {0.002, 0.002, 0.001}, 1.0},
                                   {{0.010, 0.0, 0.010}, {0.002, 0.002, 0.001}, 0.05}};  // -26 dB
  const si::Volume v = makeVolume(blobs, 0.01);
  si::DetectionOptions o;
  o.threshold_db = -20.0;
  EXPECT_EQ(si::extractDefects(v, o).defects.size(), 1u);  // the weak one is below -20 dB
  o.threshold_db = -30.0;
  EXPECT_EQ(si::extractDefects(v, o).defects.size(), 2u);
  o.snr_db = 30.0;  // 0.005 x 31.6 = 0.16 > 0.05: the noise floor rules
  const si::DetectionResult r = si::extractDefects(v, o);
  EXPECT_EQ(r.defects.size(), 1u);
  EXPECT_NEAR(r.detection_level, 0.005 * std::pow(10.0, 1.5), 0.02);
  // A fixed reference: peak dB re it.
  o = si::DetectionOptions();
  o.reference_amplitude = 2.0;
  EXPECT_NEAR(si::extractDefects(v, o).defects.at(0).peak_db, -6.02, 0.1);
}

TEST(Defects, OneDefectSeenOnTwoLinesIsOneDefect) {
  // A long reflector whose middle was missed (a gap of 1.5 mm between two scan lines' coverage): two components,
  // one defect once merged; with no merge distance, two.
  std::vector<Blob> blobs = {{{-0.006, 0.0, 0.010}, {0.006, 0.0015, 0.001}, 1.0},
                             {{0.0025, 0.0, 0.010}, {0.006, 0.0015, 0.001}, 0.9}};
  si::Volume v = makeVolume(blobs, 0.01);
  for (int iz = 0; iz < v.grid.nz; ++iz)
    for (int iy = 0; iy < v.grid.ny; ++iy)
      for (int ix = 0; ix < v.grid.nx; ++ix) {
        const double x = v.grid.centre(ix, iy, iz)[0];
        if (x > -0.0025 && x < -0.0010) {
          v.hits[v.grid.index(ix, iy, iz)] = 0;
          v.value[v.grid.index(ix, iy, iz)] = 0.0f;
        }
      }
  si::DetectionOptions o;
  o.merge_distance = 0.0;
  EXPECT_EQ(si::extractDefects(v, o).defects.size(), 2u);
  o.merge_distance = 3e-3;
  const si::DetectionResult r = si::extractDefects(v, o);
  ASSERT_EQ(r.defects.size(), 1u);
  EXPECT_EQ(r.defects[0].merged, 2);
  // -6 dB of the merged peak (1.0): the first blob's half width (3 mm) on the left; on the right where the 0.9 blob
  // falls to 0.5, sigma sqrt(2 ln 1.8) = 2.76 mm past its centre.
  EXPECT_NEAR(r.defects[0].box_min[0], -0.0090, 0.3e-3);
  EXPECT_NEAR(r.defects[0].box_max[0], 0.0025 + 0.00276, 0.3e-3);
}

TEST(Defects, FramesThatSawIt) {
  const std::vector<Blob> blobs = {{{0.0, 0.0, 0.010}, {0.002, 0.002, 0.001}, 1.0}};
  const si::Volume v = makeVolume(blobs, 0.01, 0.5e-3);
  si::DetectionResult r = si::extractDefects(v, si::DetectionOptions());
  ASSERT_EQ(r.defects.size(), 1u);
  snake_ut::TfmImage im;
  im.grid = snake_ut::ImagingGrid::centred(0.0, 0.010, 0.5e-3, 21, 21);
  im.amplitude.assign(im.grid.pixels(), 0.01f);
  im.amplitude[10 * 21 + 10] = 0.9f;  // at (0, 0.010) in the image plane
  snake_ut::ProbePose on;             // plane y = 0 through the defect
  snake_ut::ProbePose off;
  off.position = {0.0, 0.005, 0.0};  // plane y = 5 mm: the bright pixel lands outside the defect's box
  si::attributeFrame(&r, v.grid, im, off, 3);
  si::attributeFrame(&r, v.grid, im, on, 4);
  si::attributeFrame(&r, v.grid, im, on, 4);  // the same frame twice counts once
  im.amplitude[10 * 21 + 10] = 0.3f;          // below half the peak
  si::attributeFrame(&r, v.grid, im, on, 5);
  EXPECT_EQ(r.defects[0].frames, std::vector<int>({4}));
}

TEST(Defects, JsonHasTheKeysAndIsDeterministic) {
  const si::Volume v = makeVolume({{{0.001, 0.002, 0.010}, {0.002, 0.002, 0.001}, 1.0}}, 0.01);
  const si::DetectionResult r = si::extractDefects(v, si::DetectionOptions());
  const std::string j = si::defectsJson(r, "specimen");
  for (const char* key : {"\"position_m\": [", "\"extent_m\": [", "\"peak_db\": ", "\"frames\": [", "\"frame_id\""})
    EXPECT_NE(j.find(key), std::string::npos) << key;
  EXPECT_EQ(j, si::defectsJson(si::extractDefects(v, si::DetectionOptions()), "specimen"));
  si::DetectionResult empty;
  EXPECT_NE(si::defectsJson(empty, "specimen").find("\"defects\": []"), std::string::npos);
}

TEST(Defects, OptionsAreValidated) {
  si::DetectionOptions o;
  o.threshold_db = 3.0;
  EXPECT_THROW(o.validate(), snake_common::OptionsError);
  const auto reader = snake_common::OptionsReader::fromString("detection: {threshold_db: -18, min_voxels: 0}\n", "t");
  EXPECT_THROW(si::loadDetectionOptions(reader.map("detection")), snake_common::OptionsError);
  const auto ok = snake_common::OptionsReader::fromString("detection: {threshold_db: -18, snr_db: 6}\n", "t");
  const si::DetectionOptions l = si::loadDetectionOptions(ok.map("detection"));
  EXPECT_DOUBLE_EQ(l.threshold_db, -18.0);
  EXPECT_DOUBLE_EQ(l.snr_db, 6.0);
}
