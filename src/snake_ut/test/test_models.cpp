// Models, YAML loading and the Fermat ray solver.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>

#include "snake_ut/errors.h"
#include "snake_ut/forward_model.h"
#include "snake_ut/ray_tracing.h"
#include "snake_ut/tfm.h"
#include "test_helpers.h"

using namespace snake_ut;

namespace {

// The 5L64 of config/probe_5l64.yaml as a flow map.
const char kProbe[] =
    "{elements: 64, pitch: 0.6e-3, element_width: 0.5e-3, elevation: 10.0e-3, centre_frequency: 5.0e6, "
    "bandwidth: 0.6}";

// @p yaml (a map) with @p key set to @p value (YAML), or removed for value "~remove".
std::string with(const std::string& yaml, const std::string& key, const std::string& value) {
  YAML::Node n = YAML::Load(yaml);
  if (value == "~remove") {
    n.remove(key);
  } else {
    n[key] = YAML::Load(value);
  }
  YAML::Emitter out;
  out << YAML::Flow << n;
  return out.c_str();
}

// Loads `root: yaml` of a document "test.yaml" with load(reader of root) and finish(); the key path of the
// OptionsError thrown, or "" when none is.
template <typename L>
std::string failingKey(const std::string& root, const std::string& yaml, L load) {
  try {
    const snake_common::OptionsReader r =
        snake_common::OptionsReader::fromString(root + ": " + yaml, "test.yaml", root);
    load(r);
    r.finish();
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("test.yaml: " + e.keyPath() + ": ", 0), 0u)
        << "the message must name the file and the key: " << e.what();
    return e.keyPath();
  }
  return "";
}

// Brute-force minimum of the two-medium travel time over the polyline, by dense sampling of every segment.
double bruteForceTime(const AcousticSetup& s, const Point2& e, const Point2& p, int per_segment) {
  const double c1 = s.couplant.velocity, c2 = s.partVelocity();
  std::vector<Point2> pts = s.surface.points;
  if (s.surface.planar) pts = {{-0.2, 0.0}, {0.2, 0.0}};
  double best = 1e9;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    for (int i = 0; i <= per_segment; ++i) {
      const double u = static_cast<double>(i) / per_segment;
      const Point2 q{pts[k].x + u * (pts[k + 1].x - pts[k].x), pts[k].z + u * (pts[k + 1].z - pts[k].z)};
      best = std::min(best, std::hypot(q.x - e.x, q.z - e.z) / c1 + std::hypot(p.x - q.x, p.z - q.z) / c2);
    }
  }
  return best;
}

}  // namespace

TEST(Models, LoadsShippedProbeFile) {
  const LinearArray a = loadProbeFile(test::configPath("probe_5l64.yaml"));
  EXPECT_EQ(a.name, "5L64");
  EXPECT_EQ(a.elements, 64);
  EXPECT_DOUBLE_EQ(a.pitch, 0.6e-3);
  EXPECT_DOUBLE_EQ(a.element_width, 0.5e-3);
  EXPECT_DOUBLE_EQ(a.elevation, 10e-3);
  EXPECT_DOUBLE_EQ(a.centre_frequency, 5e6);
  EXPECT_NEAR(a.bandwidth, 0.6, 1e-12);
  EXPECT_NEAR(a.aperture(), 63 * 0.6e-3 + 0.5e-3, 1e-12);
}

TEST(Models, LoadsShippedTfmConfig) {
  const TfmConfig c = loadTfmConfigFiles(test::configPath("tfm.yaml"), test::configPath("probe_5l64.yaml"));
  EXPECT_EQ(c.setup.probe.elements, 64);
  EXPECT_EQ(c.setup.couplant.type, CouplingType::kWedge);
  EXPECT_NEAR(c.setup.couplant.angle, 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.setup.couplant.height, 0.008);
  EXPECT_DOUBLE_EQ(c.setup.couplant.velocity, 2330.0);
  EXPECT_TRUE(std::isnan(c.setup.couplant.x_offset));
  EXPECT_TRUE(c.setup.surface.planar);
  EXPECT_DOUBLE_EQ(c.setup.specimen.c_l, 5900.0);
  EXPECT_DOUBLE_EQ(c.setup.specimen.c_s, 3230.0);
  EXPECT_DOUBLE_EQ(c.setup.specimen.thickness, 0.040);
  EXPECT_EQ(c.setup.mode, WaveMode::kLongitudinal);
  EXPECT_EQ(c.tfm.grid.nx, 401);
  EXPECT_EQ(c.tfm.grid.nz, 401);
  EXPECT_NEAR(c.tfm.grid.dx(), 1e-4, 1e-12);
  EXPECT_NEAR(c.tfm.grid.dz(), 1e-4, 1e-12);
  EXPECT_EQ(c.tfm.matrix, MatrixMode::kHalf);
  EXPECT_TRUE(c.tfm.band_pass.enabled);
  EXPECT_EQ(c.tfm.interpolation, TfmInterpolation::kNearest);
  EXPECT_EQ(c.tfm.upsample, 2);
  const ForwardModelOptions fm = loadForwardModelFile(test::configPath("tfm.yaml"));
  EXPECT_DOUBLE_EQ(fm.sampling_rate, 60e6);
  EXPECT_EQ(fm.samples, 2048);
  EXPECT_EQ(fm.bits, 12);
}

TEST(Models, BadValuesNameTheKey) {
  const auto probe = [](const snake_common::OptionsReader& r) { loadLinearArray(r); };
  EXPECT_EQ(failingKey("probe", kProbe, probe), "");
  EXPECT_EQ(failingKey("probe", with(kProbe, "pitch", "-1.0"), probe), "probe.pitch");
  EXPECT_EQ(failingKey("probe", with(kProbe, "elements", "0"), probe), "probe.elements");
  EXPECT_EQ(failingKey("probe", with(kProbe, "element_width", "1.0e-3"), probe), "probe.element_width");
  EXPECT_EQ(failingKey("probe", with(kProbe, "elements", "sixty"), probe), "probe.elements");
  EXPECT_EQ(failingKey("probe", with(kProbe, "pich", "0.6e-3"), probe), "probe.pich");
  // The probe is hardware: none of its dimensions defaults.
  for (const char* key : {"elements", "pitch", "element_width", "elevation", "centre_frequency", "bandwidth"})
    EXPECT_EQ(failingKey("probe", with(kProbe, key, "~remove"), probe), std::string("probe.") + key);
  const auto couplant = [](const snake_common::OptionsReader& r) { loadCouplant(r); };
  const std::string wedge = "{type: wedge, velocity: 2330.0, angle_deg: 10.0, height: 0.008}";
  EXPECT_EQ(failingKey("couplant", wedge, couplant), "");
  EXPECT_EQ(failingKey("couplant", "{type: gel}", couplant), "couplant.type");
  EXPECT_EQ(failingKey("couplant", "{velocity: 2330.0}", couplant), "couplant.type");
  EXPECT_EQ(failingKey("couplant", with(wedge, "angle_deg", "85"), couplant), "couplant.angle_deg");
  EXPECT_EQ(failingKey("couplant", with(wedge, "height", "-0.01"), couplant), "couplant.height");
  for (const char* key : {"velocity", "angle_deg", "height"})
    EXPECT_EQ(failingKey("couplant", with(wedge, key, "~remove"), couplant), std::string("couplant.") + key);
  EXPECT_EQ(failingKey("couplant", "{type: immersion}", couplant), "couplant.height");
  EXPECT_EQ(failingKey("couplant", "{type: contact}", couplant), "");
  const auto specimen = [](const snake_common::OptionsReader& r) { loadSpecimen(r); };
  EXPECT_EQ(failingKey("specimen", "{c_s: 7000}", specimen), "specimen.c_s");
  EXPECT_EQ(failingKey("specimen", "{attenuation: -1}", specimen), "specimen.attenuation");
  const auto surface = [](const snake_common::OptionsReader& r) { loadFrontSurface(r); };
  EXPECT_EQ(failingKey("front_surface", "{type: polyline, points: [[0.0, 0.0], [-1.0, 0.0]]}", surface),
            "front_surface.points");
  EXPECT_EQ(failingKey("front_surface", "{type: polyline, points: [[0.0, 0.0], [1.0, a]]}", surface),
            "front_surface.points[1]");
  EXPECT_EQ(failingKey("front_surface", "{type: arc}", surface), "front_surface.radius");
  const auto tfm = [](const snake_common::OptionsReader& r) { loadTfmOptions(r); };
  EXPECT_EQ(failingKey("tfm", "{grid: {nx: 0}}", tfm), "tfm.grid.nx");
  EXPECT_EQ(failingKey("tfm", "{grid: {x_min: 0.01, x_max: 0.0}}", tfm), "tfm.grid.x_max");
  EXPECT_EQ(failingKey("tfm", "{grid: {nx: 10, ny: 10}}", tfm), "tfm.grid.ny");
  EXPECT_EQ(failingKey("tfm", "{matrix: quarter}", tfm), "tfm.matrix");
  EXPECT_EQ(failingKey("tfm", "{tile_pixels: 12}", tfm), "tfm.tile_pixels");
  EXPECT_EQ(failingKey("tfm", "{band_pass: {low: 9.0e6, high: 2.0e6}}", tfm), "tfm.band_pass.high");
  EXPECT_EQ(failingKey("tfm", "{interpolation: cubic}", tfm), "tfm.interpolation");
  EXPECT_EQ(failingKey("tfm", "{interpolation: [nearest]}", tfm), "tfm.interpolation");
  EXPECT_EQ(failingKey("tfm", "{upsample: 0}", tfm), "tfm.upsample");
  EXPECT_EQ(failingKey("tfm", "{upsample: 9}", tfm), "tfm.upsample");
  EXPECT_EQ(failingKey("tfm", "{upsample: 2.5}", tfm), "tfm.upsample");
  EXPECT_EQ(failingKey("tfm", "{upsample: 4, interpolation: linear}", tfm), "");
  try {
    loadTfmOptions(snake_common::OptionsReader::fromString("tfm: {interpolation: cubic}", "test.yaml", "tfm"));
    ADD_FAILURE() << "interpolation: cubic accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("must be nearest or linear, not 'cubic'"), std::string::npos) << e.what();
  }
  const TfmOptions linear4 = loadTfmOptions(snake_common::OptionsReader::fromString(
      "tfm: {upsample: 4, interpolation: linear, matrix: full}", "test.yaml", "tfm"));
  EXPECT_EQ(linear4.upsample, 4);
  EXPECT_EQ(linear4.interpolation, TfmInterpolation::kLinear);
  EXPECT_EQ(linear4.matrix, MatrixMode::kFull);
  const auto forward = [](const snake_common::OptionsReader& r) { loadForwardModelOptions(r); };
  EXPECT_EQ(failingKey("forward_model", "{bits: 40}", forward), "forward_model.bits");
  EXPECT_EQ(failingKey("forward_model", "{bitz: 12}", forward), "forward_model.bitz");
  const auto defects = [](const snake_common::OptionsReader& r) { loadDefects(r, "defects"); };
  EXPECT_EQ(failingKey("scene", "{defects: [{type: crack, x: 0, z: 0.01}]}", defects), "scene.defects[0].type");
  EXPECT_EQ(failingKey("scene", "{defects: [{type: sdh, x: 0, z: -0.01}]}", defects), "scene.defects[0].z");
  EXPECT_EQ(failingKey("scene", "{defects: [{type: sdh, z: 0.01}]}", defects), "scene.defects[0].x");
  EXPECT_EQ(failingKey("scene", "{defects: [{x: 0, z: 0.01, depth: 1}]}", defects), "scene.defects[0].depth");
  EXPECT_EQ(failingKey("scene", "{}", defects), "");
}

TEST(Models, TfmFilesRefuseUnknownKeysAndNameTheirFile) {
  const std::string dir = (testing::TempDir().empty() ? std::string("/tmp/") : testing::TempDir());
  const std::string tfm = dir + "tfm_unknown_key.yaml", probe = dir + "probe_missing_key.yaml";
  YAML::Node n = YAML::LoadFile(test::configPath("tfm.yaml"));
  n["specimen"]["c_ll"] = 5900.0;
  std::ofstream(tfm) << n;
  try {
    loadTfmConfigFiles(tfm, test::configPath("probe_5l64.yaml"));
    ADD_FAILURE() << "specimen.c_ll accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.kind(), snake_common::OptionsErrorKind::kUnknownKey);
    EXPECT_EQ(e.file(), tfm);
    EXPECT_EQ(e.keyPath(), "specimen.c_ll");
  }
  YAML::Node p = YAML::LoadFile(test::configPath("probe_5l64.yaml"));
  p["probe"].remove("pitch");
  std::ofstream(probe) << p;
  try {
    loadTfmConfigFiles(test::configPath("tfm.yaml"), probe);
    ADD_FAILURE() << "a probe without pitch accepted";
  } catch (const snake_common::OptionsError& e) {
    EXPECT_EQ(e.kind(), snake_common::OptionsErrorKind::kMissing);
    EXPECT_EQ(e.file(), probe);
    EXPECT_EQ(e.keyPath(), "probe.pitch");
  }
}

TEST(Models, ElementPositions) {
  AcousticSetup s = test::contactSteel();
  std::vector<Point2> e = s.elementPositions();
  ASSERT_EQ(e.size(), 64u);
  EXPECT_NEAR(e.front().x, -0.0189, 1e-12);
  EXPECT_NEAR(e.back().x, 0.0189, 1e-12);
  EXPECT_EQ(e[10].z, 0.0);
  s = test::wedgeSteel();
  e = s.elementPositions();
  EXPECT_NEAR(e[0].z, -0.008, 1e-12);
  EXPECT_NEAR(e[63].z, -(0.008 + 63 * 0.6e-3 * std::sin(10.0 * M_PI / 180)), 1e-12);
  EXPECT_NEAR(std::hypot(e[1].x - e[0].x, e[1].z - e[0].z), 0.6e-3, 1e-12);
  EXPECT_NEAR(0.5 * (e[0].x + e[63].x), 0.0, 1e-12);  // centred by default
}

// A contact array sits where couplant.x_offset puts its first element (NaN: centred), flat on the surface.
TEST(Models, ContactElementPositionsHonourXOffset) {
  AcousticSetup s = test::contactSteel();
  s.couplant.x_offset = 0.005 - 0.0189;
  const std::vector<Point2> e = s.elementPositions();
  ASSERT_EQ(e.size(), 64u);
  EXPECT_NEAR(e.front().x, 0.005 - 0.0189, 1e-12);
  EXPECT_NEAR(e.back().x, 0.005 + 0.0189, 1e-12);
  EXPECT_NEAR(e[1].x - e[0].x, 0.6e-3, 1e-12);
  for (const Point2& p : e) EXPECT_EQ(p.z, 0.0);
  s.couplant.x_offset = std::nan("");
  EXPECT_NEAR(s.elementPositions().front().x, -0.0189, 1e-12);
}

TEST(RaySolver, PlanarSatisfiesSnellAndMatchesBruteForce) {
  const AcousticSetup s = test::wedgeSteel();
  const RaySolver solver(s);
  const std::vector<Point2> elements = s.elementPositions();
  const Point2 targets[] = {{0.0, 0.02}, {0.015, 0.005}, {-0.02, 0.035}, {0.0301, 0.0011}};
  for (int e : {0, 20, 63}) {
    for (const Point2& p : targets) {
      const RayPath r = solver.trace(elements[e], p);
      const double sin1 = (r.entry.x - elements[e].x) / r.length1;
      const double sin2 = (p.x - r.entry.x) / r.length2;
      EXPECT_NEAR(sin1 / s.couplant.velocity, sin2 / s.specimen.c_l, 1e-12);
      EXPECT_NEAR(r.entry.z, 0.0, 0.0);
      const double bf = bruteForceTime(s, elements[e], p, 200000);
      EXPECT_LE(r.time, bf + 1e-15);
      EXPECT_NEAR(r.time, bf, 1e-12);
    }
  }
}

TEST(RaySolver, PolylineMatchesBruteForceAndPlanar) {
  AcousticSetup s = test::wedgeSteel();
  s.couplant.type = CouplingType::kImmersion;
  s.couplant.velocity = 1480.0;
  s.couplant.angle = 0.0;
  s.couplant.height = 0.010;
  const std::vector<Point2> elements = s.elementPositions();
  for (double radius : {0.06, -0.08}) {  // convex and concave
    s.surface = FrontSurface::arc(radius, -0.04, 0.04, 80);
    const RaySolver solver(s);
    for (int e : {0, 31, 63}) {
      for (const Point2& p : {Point2{0.0, 0.02}, Point2{0.012, 0.008}, Point2{-0.018, 0.03}}) {
        const RayPath r = solver.trace(elements[e], p);
        const double bf = bruteForceTime(s, elements[e], p, 4000);
        EXPECT_LE(r.time, bf + 1e-15) << "radius " << radius << " element " << e;
        EXPECT_NEAR(r.time, bf, 2e-12) << "radius " << radius << " element " << e;
        EXPECT_NEAR(r.entry.z, s.surface.heightAt(r.entry.x), 1e-12);
      }
    }
  }
  // A two-point polyline along z = 0 is the planar case.
  AcousticSetup flat = s;
  flat.surface = FrontSurface{};
  AcousticSetup line = s;
  line.surface.planar = false;
  line.surface.points = {{-0.1, 0.0}, {0.1, 0.0}};
  const RaySolver a(flat), b(line);
  for (int e : {0, 40}) {
    EXPECT_NEAR(a.time(elements[e], {0.003, 0.017}), b.time(elements[e], {0.003, 0.017}), 1e-15);
    Point2 qa, qb;
    EXPECT_NEAR(a.reflectionTime(elements[e], elements[63 - e], &qa),
                b.reflectionTime(elements[e], elements[63 - e], &qb), 1e-15);
    EXPECT_NEAR(qa.x, qb.x, 1e-9);
  }
}

TEST(RaySolver, ContactIsStraight) {
  const AcousticSetup s = test::contactSteel();
  const RaySolver solver(s);
  EXPECT_NEAR(solver.time({0.001, 0.0}, {0.004, 0.004}), 0.005 / 5900.0, 1e-18);
  AcousticSetup shear = s;
  shear.mode = WaveMode::kShear;
  EXPECT_NEAR(RaySolver(shear).time({0.0, 0.0}, {0.0, 0.01}), 0.01 / 3230.0, 1e-18);
}

TEST(RaySolver, ReflectionTimePlanarIsMirror) {
  const AcousticSetup s = test::wedgeSteel();
  const RaySolver solver(s);
  const std::vector<Point2> e = s.elementPositions();
  Point2 q;
  const double t = solver.reflectionTime(e[3], e[50], &q);
  EXPECT_NEAR(t, std::hypot(e[50].x - e[3].x, e[50].z + e[3].z) / 2330.0, 1e-15);
  // Equal angles at the reflection point.
  EXPECT_NEAR((q.x - e[3].x) / -e[3].z, (e[50].x - q.x) / -e[50].z, 1e-9);
  EXPECT_THROW(RaySolver(test::contactSteel()).reflectionTime(e[0], e[1]), DataError);
}

TEST(RaySolver, GoldenSection) {
  double x = 0;
  const double v = goldenSectionMinimum([](double u) { return (u - 0.3) * (u - 0.3) + 2.0; }, -1.0, 1.0, 1e-10, &x);
  EXPECT_NEAR(x, 0.3, 1e-7);  // a flat minimum limits the argmin to ~sqrt(machine epsilon)
  EXPECT_NEAR(v, 2.0, 1e-15);
}

TEST(Fmc, ContainerFormats) {
  FmcData f(2, 3, 4, 60e6, 1e-6, SampleFormat::kInt16, 0.5);
  f.int16Data()[f.index(1, 2, 3)] = -8;
  EXPECT_FLOAT_EQ(f.sample(1, 2, 3), -4.0f);
  std::vector<float> a(4);
  f.ascan(1, 2, a.data());
  EXPECT_FLOAT_EQ(a[3], -4.0f);
  EXPECT_THROW(f.floatData(), DataError);
  FmcData g(2, 2, 8, 60e6, 0.0, SampleFormat::kFloat32);
  g.floatData()[g.index(0, 1, 7)] = 1.5f;
  EXPECT_FLOAT_EQ(g.sample(0, 1, 7), 1.5f);
  EXPECT_THROW(g.int16Data(), DataError);
  EXPECT_THROW(FmcData(0, 2, 8, 60e6, 0.0, SampleFormat::kFloat32), DataError);
  EXPECT_THROW(FmcData(2, 2, 8, -1.0, 0.0, SampleFormat::kFloat32), DataError);
  EXPECT_THROW(g.ascan(2, 0, a.data()), DataError);
}
