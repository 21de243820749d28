// Probe pose -> 2-D acoustic scene and FMC: a probe over a known SDH sees it at the right depth; a lifted or tilted
// probe loses coupling (no part echoes); elevation factor; pipe curvature; the shipped scenes and probe/tfm files.
#include <snake_sim/instrument/instrument_options.h>
#include <snake_sim/instrument/probe_view.h>
#include <snake_ut/errors.h>
#include <snake_ut/ray_tracing.h>
#include <snake_ut/tfm.h>
#include <snake_world/scene.h>

#include <gtest/gtest.h>

#include <cmath>

namespace si = snake_sim::instrument;

namespace {

const snake_world::Scene& plateScene() {
  static const snake_world::Scene scene =
      snake_world::loadScene(std::string(SNAKE_SCENES_DIR) + "/plate_behind_wall.yaml");
  return scene;
}

const snake_world::Defect& defect(const snake_world::Specimen& s, const std::string& id) {
  for (const auto& d : s.defects)
    if (d.id == id) return d;
  throw std::runtime_error("no defect " + id);
}

/** @brief Probe frame at @p xyz in the specimen frame, rotated by @p angle about @p axis (identity: z into it). */
snake_world::Pose probeAt(const Eigen::Vector3d& xyz, double angle = 0.0,
                          const Eigen::Vector3d& axis = Eigen::Vector3d::UnitY()) {
  snake_world::Pose p = snake_world::Pose::Identity();
  p.translation() = xyz;
  p.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  return p;
}

snake_ut::TfmConfig tfmConfig() { return snake_ut::loadTfmConfigFiles(SNAKE_TFM_YAML, SNAKE_PROBE_YAML); }

/** @brief The shipped forward model with the noise turned down, so echo times and absences are exact. */
snake_ut::ForwardModelOptions modelOptions() {
  snake_ut::ForwardModelOptions o = snake_ut::loadForwardModelFile(SNAKE_TFM_YAML);
  o.noise_rms = 1e-6;
  return o;
}

snake_ut::AcquisitionConfig acquisition(int elements) {
  snake_ut::AcquisitionConfig c;
  c.elements = static_cast<std::uint16_t>(elements);
  c.samples = 1024;
  c.gain_db = 12.0;
  return c;
}

/** @brief Largest |sample| of A-scan (k, k) in [t0, t1] s and its time. */
double peakIn(const snake_ut::FmcData& f, int k, double t0, double t1, double* at = nullptr) {
  double best = 0.0;
  for (int i = 0; i < f.sampleCount(); ++i) {
    const double t = f.startTime() + i / f.samplingRate();
    if (t < t0 || t > t1) continue;
    const double v = std::abs(f.sample(k, k, i));
    if (v > best) {
      best = v;
      if (at) *at = t;
    }
  }
  return best;
}

}  // namespace

TEST(SimInstrumentGeometry, ProbeOverSdhSeesItAtItsDepth) {
  const snake_world::Specimen& s = plateScene().specimen;
  const snake_world::Defect& sdh = defect(s, "sdh_base_3mm");  // axis along specimen y = the probe's elevation
  const snake_ut::TfmConfig tfm = tfmConfig();
  si::GeometryOptions geometry;
  const si::ProbeView view =
      si::viewFromProbe(s, probeAt({sdh.position.x(), sdh.position.y(), 0.0}), tfm.setup.probe, geometry);
  ASSERT_TRUE(view.coupled) << view.reason;
  EXPECT_NEAR(view.gap, 0.0, 1e-12);
  EXPECT_NEAR(view.thickness, 0.020, 1e-12);
  ASSERT_EQ(view.defect_ids.size(), 1u);  // the others are far from the imaging plane
  EXPECT_EQ(view.defect_ids[0], "sdh_base_3mm");
  EXPECT_EQ(view.defects[0].type, snake_ut::DefectType::kSideDrilledHole);
  EXPECT_NEAR(view.defects[0].position.x, 0.0, 1e-12);
  EXPECT_NEAR(view.defects[0].position.z, 0.008, 1e-12);
  EXPECT_NEAR(view.defects[0].amplitude, 1.0, 1e-12);

  // The FMC: the pulse-echo A-scan of the centre element peaks at the wedge + steel time to the hole's top.
  const int elements = 16, k = 8;
  si::FrameSynthesizer synth(s, tfm.setup, modelOptions(), geometry);
  const snake_ut::FmcData fmc =
      synth.synthesize(probeAt({sdh.position.x(), sdh.position.y(), 0.0}), acquisition(elements), 0);
  ASSERT_EQ(fmc.txCount(), elements);
  ASSERT_EQ(fmc.format(), snake_ut::SampleFormat::kInt16);
  snake_ut::AcousticSetup setup = tfm.setup;
  setup.probe.elements = elements;
  setup.specimen.c_l = s.material.c_l;
  const snake_ut::RaySolver solver(setup);
  const double expected = 2.0 * solver.time(setup.elementPositions()[k], {0.0, 0.008 - 0.0015});
  double at = 0.0;
  const double peak = peakIn(fmc, k, expected - 1.5e-6, expected + 1.5e-6, &at);
  EXPECT_NEAR(at, expected, 0.15e-6) << "echo at " << at * 1e6 << " us, expected " << expected * 1e6 << " us";
  // Away from the hole (same depth window) only noise.
  const snake_ut::FmcData clear = synth.synthesize(probeAt({-0.130, -0.080, 0.0}), acquisition(elements), 0);
  EXPECT_GT(peak, 5.0 * peakIn(clear, k, expected - 1.5e-6, expected + 1.5e-6));
}

TEST(SimInstrumentGeometry, GapWithinComplianceIsClosedBeyondItIsLifted) {
  const snake_world::Specimen& s = plateScene().specimen;
  const snake_world::Defect& sdh = defect(s, "sdh_base_3mm");
  const snake_ut::TfmConfig tfm = tfmConfig();
  si::GeometryOptions geometry;
  geometry.compliance = 0.002;
  // 1.5 mm off the surface: the compliant end effector closes the gap, the hole stays 8 mm below the surface.
  si::ProbeView v =
      si::viewFromProbe(s, probeAt({sdh.position.x(), sdh.position.y(), -0.0015}), tfm.setup.probe, geometry);
  EXPECT_TRUE(v.coupled) << v.reason;
  EXPECT_NEAR(v.gap, 0.0015, 1e-12);
  ASSERT_EQ(v.defects.size(), 1u);
  EXPECT_NEAR(v.defects[0].position.z, 0.008, 1e-12);
  // 5 mm off: lifted.
  v = si::viewFromProbe(s, probeAt({sdh.position.x(), sdh.position.y(), -0.005}), tfm.setup.probe, geometry);
  EXPECT_FALSE(v.coupled);
  EXPECT_NE(v.reason.find("lifted 5.0 mm"), std::string::npos) << v.reason;
  EXPECT_EQ(v.pushed, 0.0);
  // Pressed 1.5 mm in: the compliance takes it up (nothing pushed); 3.5 mm in: it is bottomed out 1.5 mm past it,
  // still coupled, the hole still 8 mm below the surface.
  v = si::viewFromProbe(s, probeAt({sdh.position.x(), sdh.position.y(), 0.0015}), tfm.setup.probe, geometry);
  EXPECT_TRUE(v.coupled) << v.reason;
  EXPECT_EQ(v.pushed, 0.0);
  v = si::viewFromProbe(s, probeAt({sdh.position.x(), sdh.position.y(), 0.0035}), tfm.setup.probe, geometry);
  EXPECT_TRUE(v.coupled) << v.reason;
  EXPECT_NEAR(v.pushed, 0.0015, 1e-12);
  ASSERT_EQ(v.defects.size(), 1u);
  EXPECT_NEAR(v.defects[0].position.z, 0.008, 1e-12);

  // The lifted probe's frame has no part echoes: no back wall, no hole; the coupled one has both.
  const int elements = 16, k = 8;
  si::FrameSynthesizer synth(s, tfm.setup, modelOptions(), geometry);
  const auto lifted = synth.synthesize(probeAt({sdh.position.x(), sdh.position.y(), -0.005}), acquisition(elements), 0);
  const auto coupled = synth.synthesize(probeAt({sdh.position.x(), sdh.position.y(), 0.0}), acquisition(elements), 0);
  snake_ut::AcousticSetup setup = tfm.setup;
  setup.probe.elements = elements;
  const snake_ut::RaySolver solver(setup);
  const double front = solver.reflectionTime(setup.elementPositions()[k], setup.elementPositions()[k]);
  const double back = front + 2.0 * 0.020 / s.material.c_l;
  const double hole = front + 2.0 * 0.0065 / s.material.c_l;
  for (double t : {hole, back}) {
    const double part = peakIn(coupled, k, t - 0.5e-6, t + 0.5e-6);
    EXPECT_GT(part, 0.01) << "coupled echo at " << t * 1e6 << " us";
    EXPECT_LT(peakIn(lifted, k, t - 0.5e-6, t + 0.5e-6), 0.1 * part) << "lifted, " << t * 1e6 << " us";
  }
  // The wedge's bottom reflects fully when nothing is coupled: stronger than the steel front wall (|R| 0.87).
  EXPECT_GT(peakIn(lifted, k, front - 0.5e-6, front + 0.5e-6), peakIn(coupled, k, front - 0.5e-6, front + 0.5e-6));
}

TEST(SimInstrumentGeometry, TiltAndOffSpecimenLoseCoupling) {
  const snake_world::Specimen& s = plateScene().specimen;
  const snake_ut::LinearArray probe = tfmConfig().setup.probe;
  si::GeometryOptions geometry;
  geometry.max_tilt = 10.0 * M_PI / 180.0;
  si::ProbeView v = si::viewFromProbe(s, probeAt({0.0, 0.05, 0.0}, 5.0 * M_PI / 180.0), probe, geometry);
  EXPECT_TRUE(v.coupled) << v.reason;
  EXPECT_NEAR(v.tilt, 5.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(v.thickness, 0.020 / std::cos(5.0 * M_PI / 180.0), 1e-12);
  v = si::viewFromProbe(s, probeAt({0.0, 0.05, 0.0}, 15.0 * M_PI / 180.0), probe, geometry);
  EXPECT_FALSE(v.coupled);
  EXPECT_NE(v.reason.find("tilted 15.0 deg"), std::string::npos) << v.reason;
  v = si::viewFromProbe(s, probeAt({0.5, 0.0, 0.0}), probe, geometry);  // beyond the plate's 300 mm length
  EXPECT_FALSE(v.on_specimen);
  EXPECT_FALSE(v.coupled);
  v = si::viewFromProbe(s, probeAt({0.0, 0.0, -0.01}, M_PI), probe, geometry);  // facing away
  EXPECT_FALSE(v.coupled);
}

TEST(SimInstrumentGeometry, ElevationFactorAndCutOff) {
  const snake_world::Specimen& s = plateScene().specimen;
  const snake_world::Defect& fbh = defect(s, "fbh_2mm");        // bottom at y = 0.05, diameter 2 mm
  const snake_ut::LinearArray probe = tfmConfig().setup.probe;  // 10 mm elevation
  si::GeometryOptions geometry;
  auto amplitudeAt = [&](double dy) {
    const si::ProbeView v =
        si::viewFromProbe(s, probeAt({fbh.position.x(), fbh.position.y() + dy, 0.0}), probe, geometry);
    for (std::size_t i = 0; i < v.defect_ids.size(); ++i)
      if (v.defect_ids[i] == "fbh_2mm") return v.defects[i].amplitude;
    return 0.0;
  };
  EXPECT_NEAR(amplitudeAt(0.0), 1.0, 1e-12);
  EXPECT_NEAR(amplitudeAt(0.001), 1.0, 1e-12);                       // within its radius
  EXPECT_NEAR(amplitudeAt(0.005), std::pow(0.25, 0.8 * 0.8), 1e-9);  // 4 mm beyond its edge: (2 x 4 / 10)^2
  EXPECT_EQ(amplitudeAt(0.030), 0.0);                                // left out
}

TEST(SimInstrumentGeometry, PipeAxialAndCircumferentialRows) {
  const snake_world::Scene scene = snake_world::loadScene(std::string(SNAKE_SCENES_DIR) + "/pipe_girth_weld.yaml");
  const snake_world::Specimen& s = scene.specimen;
  const snake_ut::LinearArray probe = tfmConfig().setup.probe;
  si::GeometryOptions geometry;
  // On the robot's side (specimen z = -0.084), z into the pipe (+z), the row along the axis (x).
  si::ProbeView v = si::viewFromProbe(s, probeAt({0.0, 0.0, -0.084}), probe, geometry);
  ASSERT_TRUE(v.coupled) << v.reason;
  EXPECT_NEAR(v.gap, 0.0, 1e-9);
  EXPECT_EQ(v.surface_radius, 0.0);  // straight along the axis
  EXPECT_NEAR(v.thickness, 0.011, 1e-9);
  bool sdh = false, notch = false;
  for (std::size_t i = 0; i < v.defect_ids.size(); ++i) {
    if (v.defect_ids[i] == "sdh_weld_2mm") {
      sdh = true;
      EXPECT_NEAR(v.defects[i].position.z, 0.006, 1e-9);
    }
    if (v.defect_ids[i] == "root_notch") {
      notch = true;
      EXPECT_NEAR(v.defects[i].position.z, 0.011, 1e-9);  // its foot on the bore
      EXPECT_NEAR(v.defects[i].height, 0.0015, 1e-9);
    }
  }
  EXPECT_TRUE(sdh);
  EXPECT_TRUE(notch);
  // The row round the pipe: the surface is an arc of the outer radius.
  v = si::viewFromProbe(s, probeAt({0.0, 0.0, -0.084}, M_PI / 2, Eigen::Vector3d::UnitZ()), probe, geometry);
  EXPECT_TRUE(v.coupled);
  EXPECT_NEAR(v.surface_radius, 0.084, 1e-9);
}

TEST(SimInstrumentGeometry, TooManyElementsRefused) {
  const snake_ut::TfmConfig tfm = tfmConfig();
  si::FrameSynthesizer synth(plateScene().specimen, tfm.setup, modelOptions(), si::GeometryOptions());
  EXPECT_THROW(synth.synthesize(probeAt({0, 0, 0}), acquisition(tfm.setup.probe.elements + 1), 0), snake_ut::DataError);
}
