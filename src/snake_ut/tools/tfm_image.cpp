/**
 * @file tfm_image.cpp
 * @brief `tfm_image`: TFM image of MFMC frames, written as HDF5 (dataset `tfm`, grid in attributes) and PNG.
 *
 * Usage: tfm_image --mfmc FILE [--frame N | --all] --setup tfm.yaml [--probe probe.yaml] --out PREFIX
 *                  [--db-range 40] [--grid X0,X1,Z0,Z1,NX,NZ (m)] [--velocity M/S | --velocity-from-file]
 *                  [--threads N] [--interpolation nearest|linear] [--upsample N] [--sequence S]
 *
 * Probe geometry comes from the file's PROBE group (or --probe, whose element count must match); the element
 * positions must form a uniform straight row along x (else refused) and place the array. Couplant, surface,
 * band-pass and wave mode come from the YAML (templates: config/tfm_contact.yaml, tfm_wedge.yaml,
 * tfm_immersion.yaml; every top-level key optional); the part velocity from --velocity, else the YAML `specimen:`
 * map when it gives one, else the file's SPECIMEN_VELOCITY. Lengths are metres everywhere (YAML, --grid, HDF5
 * attributes). FMC sequences (one element per law, all N x N pairs) are
 * imaged with TfmEngine; sequences whose receive laws name one element each and whose transmit laws fire any
 * set of elements with delays (plane waves, as in the Bristol example file) are imaged by delay-and-sum with
 * the transmit wavefront taken as the earliest arrival min_k(delay_k + tau_k(r)) over the law's elements.
 * Every input problem ends with exit code 2 and a message naming it (the usage follows command-line errors
 * only); --help prints the usage on stdout and exits 0. The last stdout line summarises how the image was formed.
 */
#include <hdf5.h>
#include <png.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "hdf5_util.h"
#include "snake_ut/errors.h"
#include "snake_ut/fmc.h"
#include "snake_ut/mfmc.h"
#include "snake_ut/models.h"
#include "snake_ut/ray_tracing.h"
#include "snake_ut/signal.h"
#include "snake_ut/tfm.h"

namespace snake_ut {
namespace tools {

/** @brief An input problem: reported on stderr, exit code 2. */
class InputError : public std::runtime_error {
 public:
  /** @brief Builds the error. @param what message naming the problem */
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/** @brief A command-line (argument) problem: the message, then the usage; exit code 2. */
class UsageError : public InputError {
 public:
  /** @brief Builds the error. @param what message naming the option */
  explicit UsageError(const std::string& what) : InputError(what) {}
};

/** @brief Command-line options of tfm_image. */
struct Options {
  std::string mfmc;                 ///< input MFMC file
  std::string setup;                ///< tfm.yaml style file
  std::string probe;                ///< optional probe YAML (replaces the file's probe geometry)
  std::string out;                  ///< output prefix
  int frame = 0;                    ///< frame to image
  bool all = false;                 ///< image every frame
  int sequence = 0;                 ///< SEQUENCE index
  double db_range = 40.0;           ///< PNG dynamic range (dB)
  bool velocity_from_file = false;  ///< use SPECIMEN_VELOCITY even when the YAML gives a velocity
  bool has_grid = false;            ///< --grid given
  ImagingGrid grid;                 ///< --grid (m)
  int threads = -1;                 ///< --threads (0: all hardware threads), -1: the setup's
  std::string interpolation;        ///< --interpolation nearest|linear, empty: the setup's
  int upsample = 0;                 ///< --upsample 1..8, 0: the setup's
  double velocity = 0.0;            ///< --velocity (m/s) of the imaging wave mode, 0: setup / file
  bool help = false;                ///< --help / -h
};

namespace {

constexpr std::size_t kMaxPixels = std::size_t{1} << 22;  // 4 Mpixel: delay tables stay within a few GB

/// Bound on |--grid coordinates|: beyond it the values look like millimetres (the unit is metres).
constexpr double kMaxGridCoordinate = 2.0;

const char kUsage[] =
    "usage: tfm_image --mfmc FILE [--frame N | --all] --setup SETUP.yaml [--probe probe.yaml] --out PREFIX\n"
    "                 [--db-range 40] [--grid X0,X1,Z0,Z1,NX,NZ] [--velocity M/S | --velocity-from-file]\n"
    "                 [--threads N] [--interpolation nearest|linear] [--upsample N] [--sequence S]\n";

const char kDescription[] =
    "\n"
    "Forms the total focusing method (TFM) image of MFMC frames (FMC sequences with the TFM engine, transmit-law\n"
    "sequences such as plane waves by delay-and-sum) and writes PREFIX.h5 (dataset tfm, or tfm_NNNN per frame with\n"
    "--all: float32 envelope amplitude, rows z, columns x, grid and units in attributes) and PREFIX.png (dB image,\n"
    "axes in mm). The probe comes from the file's PROBE group (--probe replaces it, same element count); its element\n"
    "positions must form a uniform straight row along x and place the array. The setup YAML gives the path model\n"
    "and part (templates: config/tfm_contact.yaml, config/tfm_wedge.yaml, config/tfm_immersion.yaml). Every\n"
    "top-level setup key is optional: tfm: (engine options and grid; default the engine's), couplant: (default\n"
    "contact; type required in the map, a wedge requires velocity, angle_deg and height, immersion requires\n"
    "height), front_surface: (default planar), specimen: (without c_l / c_s the file's SPECIMEN_VELOCITY),\n"
    "wave_mode (default longitudinal); forward_model: is ignored; any other key is refused. All lengths are\n"
    "metres (SI), in the YAML, --grid and the HDF5 attributes.\n"
    "\n"
    "  --mfmc FILE            MFMC (HDF5) file (required)\n"
    "  --setup FILE           setup YAML (required)\n"
    "  --out PREFIX           output prefix: PREFIX.h5, PREFIX.png (required)\n"
    "  --frame N | --all      frame to image (default 0), or every frame\n"
    "  --sequence S           SEQUENCE index (default 0)\n"
    "  --probe FILE           probe YAML replacing the file's probe geometry\n"
    "  --grid X0,X1,Z0,Z1,NX,NZ  pixel centres in metres and pixel counts (default tfm.grid, else automatic);\n"
    "                         |coordinates| above 2 m are refused as millimetres\n"
    "  --velocity M/S         part velocity of the wave mode, overrides the setup and the file\n"
    "  --velocity-from-file   the file's SPECIMEN_VELOCITY even when the setup gives one\n"
    "  --threads N            worker threads, 0: all hardware threads (default tfm.threads)\n"
    "  --interpolation nearest|linear  sample lookup (default tfm.interpolation)\n"
    "  --upsample N           1..8, record upsampling before the lookup (default tfm.upsample)\n"
    "  --db-range DB          PNG dynamic range, (0, 200] dB (default 40)\n"
    "  -h, --help             this text\n"
    "\n"
    "Exit code 0 on success, 2 with a message naming the problem. The last stdout line names the path model, wave\n"
    "mode, velocity and its source, matrix handling, interpolation, upsampling, threads, grid (m) and time.\n";

double parseNumber(const std::string& opt, const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw UsageError(opt + ": '" + s + "' is not a number");
  }
}

int parseInt(const std::string& opt, const std::string& s) {
  const double v = parseNumber(opt, s);
  if (v != std::floor(v) || std::fabs(v) > 1e9) throw UsageError(opt + ": '" + s + "' is not an integer");
  return static_cast<int>(v);
}

}  // namespace

/**
 * @brief Parses argv into Options; throws UsageError naming the bad option.
 * @param argc argument count @param argv arguments
 */
Options parseArgs(int argc, char** argv) {
  Options o;
  bool has_frame = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw UsageError(a + ": missing value");
      return argv[++i];
    };
    if (a == "--mfmc") {
      o.mfmc = value();
    } else if (a == "--setup") {
      o.setup = value();
    } else if (a == "--probe") {
      o.probe = value();
    } else if (a == "--out") {
      o.out = value();
    } else if (a == "--frame") {
      o.frame = parseInt(a, value());
      has_frame = true;
    } else if (a == "--all") {
      o.all = true;
    } else if (a == "--sequence") {
      o.sequence = parseInt(a, value());
    } else if (a == "--db-range") {
      o.db_range = parseNumber(a, value());
      if (!(o.db_range > 0.0 && o.db_range <= 200.0)) throw UsageError("--db-range: must be in (0, 200] dB");
    } else if (a == "--velocity-from-file") {
      o.velocity_from_file = true;
    } else if (a == "--grid") {
      std::stringstream ss(value());
      std::vector<std::string> parts;
      std::string p;
      while (std::getline(ss, p, ',')) parts.push_back(p);
      if (parts.size() != 6) throw UsageError("--grid: expected X0,X1,Z0,Z1,NX,NZ (metres and pixel counts)");
      double* const coordinate[4] = {&o.grid.x_min, &o.grid.x_max, &o.grid.z_min, &o.grid.z_max};
      for (int k = 0; k < 4; ++k) {
        *coordinate[k] = parseNumber(a, parts[k]);
        if (std::fabs(*coordinate[k]) > kMaxGridCoordinate)
          throw UsageError(
              "--grid: '" + parts[k] +
              "' is beyond 2 m: X0,X1,Z0,Z1 are in metres (SI, like the setup's tfm.grid), not millimetres; e.g. " +
              "-0.005,0.005,0.010,0.020,101,101 for x -5..5 mm, z 10..20 mm");
      }
      o.grid.nx = parseInt(a, parts[4]);
      o.grid.nz = parseInt(a, parts[5]);
      if (o.grid.nx < 2 || o.grid.nz < 2 || o.grid.nx > 8192 || o.grid.nz > 8192)
        throw UsageError("--grid: NX and NZ must be in [2, 8192]");
      try {
        o.grid.validate("--grid");
      } catch (const snake_common::OptionsError& e) {
        throw UsageError(e.what());
      }
      o.has_grid = true;
    } else if (a == "--threads") {
      o.threads = parseInt(a, value());
      if (o.threads < 0 || o.threads > 256) throw UsageError("--threads: must be an integer in [0, 256] (0: all)");
    } else if (a == "--interpolation") {
      o.interpolation = value();
      if (o.interpolation != "nearest" && o.interpolation != "linear")
        throw UsageError("--interpolation: '" + o.interpolation + "' is neither nearest nor linear");
    } else if (a == "--upsample") {
      o.upsample = parseInt(a, value());
      if (o.upsample < 1 || o.upsample > 8) throw UsageError("--upsample: must be an integer in [1, 8]");
    } else if (a == "--velocity") {
      o.velocity = parseNumber(a, value());
      if (!(o.velocity >= 100.0 && o.velocity <= 20000.0))
        throw UsageError("--velocity: must be in [100, 20000] m/s (the part velocity of the imaging wave mode)");
    } else if (a == "-h" || a == "--help") {
      o.help = true;
    } else {
      throw UsageError("unknown option '" + a + "'");
    }
  }
  if (o.help) return o;
  if (o.mfmc.empty()) throw UsageError("--mfmc FILE is required");
  if (o.setup.empty()) throw UsageError("--setup FILE is required");
  if (o.out.empty()) throw UsageError("--out PREFIX is required");
  if (o.all && has_frame) throw UsageError("--frame and --all exclude each other");
  if (o.frame < 0) throw UsageError("--frame: must be >= 0");
  if (o.velocity > 0.0 && o.velocity_from_file)
    throw UsageError("--velocity and --velocity-from-file exclude each other");
  return o;
}

/**
 * @brief Loads a tfm.yaml style file, `tfm:` optional (snake_common::OptionsError naming the file and key).
 * @param path file
 */
TfmSetupFile loadSetupFile(const std::string& path) {
  if (!std::ifstream(path).good()) throw InputError("setup file not found: " + path);
  return loadTfmSetup(snake_common::OptionsReader::fromFile(path), /*require_tfm=*/false);
}

namespace {

double norm3(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Median of positive values (0 when none).
double medianPositive(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double a) { return !(a > 0.0) || !std::isfinite(a); }), v.end());
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

/**
 * @brief Linear array equivalent to an MFMC PROBE group: element count, pitch (median centre spacing),
 *        width (2 |ELEMENT_MINOR|), elevation (2 |ELEMENT_MAJOR|), centre frequency. Throws InputError.
 * @param p probe group @param x_first receives the first element's x in the probe frame (m)
 */
LinearArray arrayFromMfmc(const MfmcProbe& p, double* x_first) {
  const int n = static_cast<int>(p.element_position.size());
  if (n < 1) throw InputError("MFMC probe " + p.path + " has no elements");
  LinearArray a;
  a.name = p.path;
  a.elements = n;
  std::vector<double> gaps, widths, lengths;
  for (int e = 0; e + 1 < n; ++e) {
    Vec3 d;
    for (int k = 0; k < 3; ++k) d[k] = p.element_position[e + 1][k] - p.element_position[e][k];
    gaps.push_back(norm3(d));
  }
  for (const Vec3& v : p.element_minor) widths.push_back(2.0 * norm3(v));
  for (const Vec3& v : p.element_major) lengths.push_back(2.0 * norm3(v));
  const double pitch = medianPositive(gaps);
  if (n > 1 && !(pitch > 0.0)) throw InputError("MFMC probe " + p.path + ": element positions coincide");
  if (n > 1) a.pitch = pitch;
  const double width = medianPositive(widths);
  a.element_width = width > 0.0 ? std::min(width, a.pitch) : 0.8 * a.pitch;
  const double length = medianPositive(lengths);
  if (length > 0.0) a.elevation = length;
  if (p.centre_frequency > 0.0 && std::isfinite(p.centre_frequency)) a.centre_frequency = p.centre_frequency;
  *x_first = std::isfinite(p.element_position[0][0]) ? p.element_position[0][0] : 0.0;
  a.validate("MFMC probe " + p.path);
  return a;
}

/** @brief What checkElementRow() found about the file's element positions. */
struct ElementRow {
  bool flat = true;    ///< every element at z = 0 (within the tolerance): flat on the surface, as a contact probe
  double z_first = 0;  ///< the first element's z (m)
};

namespace {

std::string mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g mm", metres * 1e3);
  return buf;
}

}  // namespace

/**
 * @brief Checks that the PROBE group's ELEMENT_POSITION is what the imaging assumes: a uniform straight row running
 *        towards +x with the element index, in the x-z plane (y constant) and, for a contact setup, flat (z
 *        constant). Tolerance 1 % of the pitch. Throws InputError naming the element (0-based) and its deviation
 *        rather than imaging positions the model cannot represent.
 * @param p probe group @param pitch array pitch (m) @param contact the setup is a contact one
 */
ElementRow checkElementRow(const MfmcProbe& p, double pitch, bool contact) {
  const std::vector<Vec3>& e = p.element_position;
  const int n = static_cast<int>(e.size());
  const double tol = 0.01 * pitch;
  const std::string where = "MFMC probe " + p.path + ": ELEMENT_POSITION of element ";
  auto pct = [&](double d) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.1f %% of the %.3g mm pitch", 100.0 * d / pitch, pitch * 1e3);
    return std::string(buf);
  };
  const std::string refused = "; refused rather than imaged wrongly (tolerance 1 % of the pitch)";
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(e[i][k])) throw InputError(where + std::to_string(i) + " is not finite");
  ElementRow row;
  row.z_first = n > 0 ? e[0][2] : 0.0;
  if (n < 2) {
    row.flat = n == 0 || std::fabs(row.z_first) <= 1e-6;
    return row;
  }
  Vec3 step;
  for (int k = 0; k < 3; ++k) step[k] = (e[n - 1][k] - e[0][k]) / (n - 1);
  if (!(step[0] > 0.0))
    throw InputError(where + std::to_string(n - 1) + " lies at x = " + mm(e[n - 1][0]) + ", element 0 at " +
                     mm(e[0][0]) + ": the row runs towards -x with the element index, the imaging needs +x" + refused);
  for (int i = 0; i < n; ++i) {
    Vec3 d;
    for (int k = 0; k < 3; ++k) d[k] = e[i][k] - (e[0][k] + i * step[k]);
    const double dev = norm3(d);
    if (dev > tol)
      throw InputError(where + std::to_string(i) + " deviates " + mm(dev) + " (" + pct(dev) +
                       ") from a uniform straight row through elements 0 and " + std::to_string(n - 1) + refused);
    if (std::fabs(e[i][1] - e[0][1]) > tol)
      throw InputError(where + std::to_string(i) + ": y differs from element 0's by " + mm(e[i][1] - e[0][1]) + " (" +
                       pct(std::fabs(e[i][1] - e[0][1])) + "): the row must lie along x" + refused);
    if (contact && std::fabs(e[i][2] - e[0][2]) > tol)
      throw InputError(where + std::to_string(i) + ": z differs from element 0's by " + mm(e[i][2] - e[0][2]) + " (" +
                       pct(std::fabs(e[i][2] - e[0][2])) +
                       "): a contact setup needs a flat row along x (a wedge or tilted probe? use a wedge or" +
                       " immersion setup)" + refused);
  }
  for (int i = 0; i < n; ++i) row.flat = row.flat && std::fabs(e[i][2]) <= std::max(tol, 1e-6);
  return row;
}

/**
 * @brief A grid for the probe when none fits: x over the aperture plus half an aperture each side, z from
 *        one wavelength to 3 apertures (at most the recorded depth), pixels of lambda / 8 (16..600 per axis).
 * @param setup acoustic setup @param max_depth deepest imageable z (m)
 */
ImagingGrid autoGrid(const AcousticSetup& setup, double max_depth) {
  const std::vector<Point2> e = setup.elementPositions();
  const double xa = e.front().x, xb = e.back().x;
  const double d = std::max(setup.probe.aperture(), 4.0 * setup.probe.pitch);
  const double lambda = setup.partVelocity() / setup.probe.centre_frequency;
  ImagingGrid g;
  g.x_min = std::min(xa, xb) - 0.5 * d;
  g.x_max = std::max(xa, xb) + 0.5 * d;
  g.z_min = lambda;
  g.z_max = std::max(g.z_min + 4.0 * lambda, std::min(3.0 * d, max_depth));
  const double step = lambda / 8.0;
  g.nx = std::clamp(static_cast<int>(std::lround((g.x_max - g.x_min) / step)) + 1, 16, 600);
  g.nz = std::clamp(static_cast<int>(std::lround((g.z_max - g.z_min) / step)) + 1, 16, 600);
  return g;
}

/**
 * @brief Whether a grid suits the probe: inside one aperture beyond either end of the array, below the
 *        surface and not deeper than the record reaches.
 * @param g grid @param setup acoustic setup @param max_depth deepest imageable z (m)
 */
bool gridFits(const ImagingGrid& g, const AcousticSetup& setup, double max_depth) {
  const std::vector<Point2> e = setup.elementPositions();
  const double d = setup.probe.aperture();
  const double lo = std::min(e.front().x, e.back().x) - d, hi = std::max(e.front().x, e.back().x) + d;
  return g.x_min >= lo && g.x_max <= hi && g.z_min > 0.0 && g.z_max <= max_depth;
}

/**
 * @brief Delay-and-sum image of one MFMC frame whose receive laws name one element each and whose transmit
 *        laws fire any elements with delays: I(r) = |sum_a h_a(min_k(d_k + tau_k(r)) + d_rx + tau_rx(r))|.
 * @param samples N_A x N_T frame @param seq sequence @param probe_index probe the laws must use
 * @param setup acoustic setup @param grid pixels @param band_pass filter @param threads worker threads
 */
TfmImage lawDelayAndSum(const std::vector<float>& samples, const MfmcSequence& seq, int probe_index,
                        const AcousticSetup& setup, const ImagingGrid& grid, const BandPassOptions& band_pass,
                        int threads) {
  const int na = seq.ascans, nt = seq.samples;
  const double fs = 1.0 / seq.time_step, t0 = seq.start_time;
  const int ne = setup.probe.elements;
  // Element entries and delays of each law, checked once.
  struct Law {
    std::vector<int> element;
    std::vector<double> delay;
  };
  std::vector<Law> laws(seq.laws.size());
  std::vector<char> used(ne, 0);
  for (std::size_t l = 0; l < seq.laws.size(); ++l) {
    const MfmcLaw& m = seq.laws[l];
    if (m.element.empty()) throw InputError("MFMC: " + m.path + " names no element (no FMC or transmit law)");
    for (std::size_t k = 0; k < m.element.size(); ++k) {
      if (k < m.probe.size() && m.probe[k] != probe_index)
        throw InputError("MFMC: " + m.path + " uses another probe than the imaged one");
      if (m.element[k] < 1 || m.element[k] > ne)
        throw InputError("MFMC: " + m.path + " names element " + std::to_string(m.element[k]) + " of a " +
                         std::to_string(ne) + "-element probe");
      laws[l].element.push_back(m.element[k] - 1);
      const double d = k < m.delay.size() && std::isfinite(m.delay[k]) ? m.delay[k] : 0.0;
      laws[l].delay.push_back(d);
    }
  }
  for (int a = 0; a < na; ++a) {
    const Law& rx = laws.at(seq.receive_law[a]);
    if (rx.element.size() != 1)
      throw InputError("MFMC: " + seq.path + " has no FMC laws: the receive law of A-scan " + std::to_string(a) +
                       " names " + std::to_string(rx.element.size()) + " elements");
    used[rx.element[0]] = 1;
    for (int e : laws.at(seq.transmit_law[a]).element) used[e] = 1;
  }
  // Analytic, band-passed A-scans.
  std::vector<std::complex<float>> h(static_cast<std::size_t>(na) * nt);
  {
    AnalyticSignal<float> as(nt, fs, band_pass);
    for (int a = 0; a < na; ++a) as.transform(&samples[static_cast<std::size_t>(a) * nt], &h[a * std::size_t(nt)]);
  }
  const std::size_t np = grid.pixels();
  const std::vector<Point2> pos = setup.elementPositions();
  const RaySolver solver(setup);
  std::vector<std::vector<float>> tau(ne);  // s, per used element and pixel
  const int nthreads = std::max(1, threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()));
  auto parallel = [&](auto&& body) {
    std::vector<std::thread> pool;
    for (int w = 0; w < nthreads; ++w)
      pool.emplace_back([&, w] {
        for (int iz = w; iz < grid.nz; iz += nthreads) body(iz);
      });
    for (auto& t : pool) t.join();
  };
  for (int e = 0; e < ne; ++e)
    if (used[e]) tau[e].assign(np, std::numeric_limits<float>::infinity());
  parallel([&](int iz) {
    for (int e = 0; e < ne; ++e) {
      if (!used[e]) continue;
      for (int ix = 0; ix < grid.nx; ++ix) {
        const double t = solver.time(pos[e], {grid.x(ix), grid.z(iz)});
        tau[e][static_cast<std::size_t>(iz) * grid.nx + ix] =
            std::isfinite(t) ? static_cast<float>(t) : std::numeric_limits<float>::infinity();
      }
    }
  });
  TfmImage image;
  image.grid = grid;
  image.amplitude.assign(np, 0.0f);
  parallel([&](int iz) {
    for (int ix = 0; ix < grid.nx; ++ix) {
      const std::size_t p = static_cast<std::size_t>(iz) * grid.nx + ix;
      std::complex<double> sum = 0.0;
      for (int a = 0; a < na; ++a) {
        const Law& tx = laws[seq.transmit_law[a]];
        const Law& rx = laws[seq.receive_law[a]];
        double t_tx = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k < tx.element.size(); ++k)
          t_tx = std::min(t_tx, tx.delay[k] + static_cast<double>(tau[tx.element[k]][p]));
        const double t = t_tx + rx.delay[0] + tau[rx.element[0]][p];
        const double s = (t - t0) * fs;
        if (!(s >= 0.0) || s > nt - 1.0) continue;
        const int i = std::min(static_cast<int>(s), nt - 2);
        const double f = s - i;
        const std::complex<float>* ha = &h[static_cast<std::size_t>(a) * nt];
        sum += std::complex<double>(ha[i]) * (1.0 - f) + std::complex<double>(ha[i + 1]) * f;
      }
      image.amplitude[p] = static_cast<float>(std::abs(sum));
    }
  });
  return image;
}

// ------------------------------------------------------------------------------------------------------------
// HDF5 output, with the MFMC module's handles and writers (src/hdf5_util.h).

/** @brief One formed image with what the HDF5 attributes record. */
struct FrameImage {
  TfmImage image;         ///< amplitudes and grid
  int frame = 0;          ///< frame index in the sequence
  double velocity = 0.0;  ///< part velocity used (m/s)
  std::string method;     ///< "fmc-tfm" or "law-das"
};

/** @brief How the images were formed: string attributes of every image dataset (name, value). */
using ImagingNotes = std::vector<std::pair<std::string, std::string>>;

namespace {

// Scalar variable-length UTF-8 string attribute (as the MFMC files' strings; h5py reads it as str).
void writeStringAttribute(hid_t obj, const char* name, const std::string& value) {
  const h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  h5::check(H5Tset_size(type.get(), H5T_VARIABLE), "string type");
  h5::check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string type");
  const char* p = value.c_str();
  h5::writeAttribute(obj, name, type.get(), type.get(), {}, &p);
}

}  // namespace

/**
 * @brief Writes the images to an HDF5 file: dataset `tfm` (one frame) or `tfm_NNNN` (one per frame),
 *        float32 nz x nx (C order: row = z, column = x), with scalar attributes x0, z0, dx, dz (m), velocity (m/s)
 *        as float64, frame, nx, nz, upsample as int32, and strings units_x0_z0_dx_dz = "m", units_velocity =
 *        "m/s", axis_order = "z,x", amplitude (what the values are), method and the @p notes. Throws InputError
 *        naming the file and what could not be written.
 * @param path file (truncated) @param images images @param per_frame_names true: `tfm_NNNN` names
 * @param notes string attributes describing the imaging (path_model, wave_mode, velocity_source, ...)
 * @param upsample record upsampling factor used
 */
void writeHdf5(const std::string& path, const std::vector<FrameImage>& images, bool per_frame_names,
               const ImagingNotes& notes, int upsample) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const h5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw InputError("cannot create " + path);
  const auto f64 = [](hid_t obj, const char* name, double v) {
    h5::writeAttribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, &v);
  };
  const auto i32 = [](hid_t obj, const char* name, int v) {
    h5::writeAttribute(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT, {}, &v);
  };
  try {
    for (const FrameImage& fi : images) {
      const ImagingGrid& g = fi.image.grid;
      char name[32];
      std::snprintf(name, sizeof name, per_frame_names ? "tfm_%04d" : "tfm", fi.frame);
      h5::writeDataset(file.get(), name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT,
                       {static_cast<hsize_t>(g.nz), static_cast<hsize_t>(g.nx)}, fi.image.amplitude.data());
      const h5::Handle ds(H5Dopen2(file.get(), name, H5P_DEFAULT), H5Dclose);
      f64(ds.get(), "x0", g.x_min);
      f64(ds.get(), "z0", g.z_min);
      f64(ds.get(), "dx", g.dx());
      f64(ds.get(), "dz", g.dz());
      f64(ds.get(), "velocity", fi.velocity);
      i32(ds.get(), "frame", fi.frame);
      i32(ds.get(), "nx", g.nx);
      i32(ds.get(), "nz", g.nz);
      i32(ds.get(), "upsample", upsample);
      writeStringAttribute(ds.get(), "units_x0_z0_dx_dz", "m");
      writeStringAttribute(ds.get(), "units_velocity", "m/s");
      writeStringAttribute(ds.get(), "axis_order", "z,x");  // row = z (dataset axis 0), column = x; C order
      writeStringAttribute(ds.get(), "amplitude", "linear envelope magnitude, arbitrary units");
      writeStringAttribute(ds.get(), "method", fi.method);
      for (const auto& n : notes) writeStringAttribute(ds.get(), n.first.c_str(), n.second);
    }
    h5::check(H5Fflush(file.get(), H5F_SCOPE_LOCAL), "flushing");
  } catch (const MfmcError& e) {
    throw InputError("HDF5 output " + path + ": " + e.what());
  }
}

// ------------------------------------------------------------------------------------------------------------
// PNG output: dB image with a colour map, axes in mm with ticks and numbers, a colour bar. Text is drawn with a
// built-in 5 x 7 bitmap font.

namespace {

struct Glyph {
  char c;
  unsigned char rows[7];  // 5 bits per row, MSB (bit 4) leftmost
};

const Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}}, {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}}, {'x', {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}},
    {'z', {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}}, {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}},
    {'d', {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'f', {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}}, {'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}},
    {'a', {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}}, {'e', {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {'/', {0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10}}, {'s', {0x00, 0x00, 0x0F, 0x10, 0x0E, 0x01, 0x1E}},
    {'c', {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}}, {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}}, {'w', {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}},
    {'l', {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}},
    {'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}}, {'o', {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}},
    {'t', {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}}, {'i', {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}},
    {'y', {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}}, {'p', {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}},
};

const Glyph* findGlyph(char c) {
  for (const Glyph& g : kFont)
    if (g.c == c) return &g;
  return nullptr;
}

struct Canvas {
  int w, h;
  std::vector<unsigned char> rgb;
  Canvas(int width, int height) : w(width), h(height), rgb(static_cast<std::size_t>(width) * height * 3, 255) {}
  void set(int x, int y, const unsigned char c[3]) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::memcpy(&rgb[(static_cast<std::size_t>(y) * w + x) * 3], c, 3);
  }
  void fill(int x0, int y0, int x1, int y1, const unsigned char c[3]) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) set(x, y, c);
  }
};

const unsigned char kBlack[3] = {0, 0, 0};

// Text width in pixels at a scale.
int textWidth(const std::string& s, int scale) {
  return s.empty() ? 0 : static_cast<int>(s.size()) * 6 * scale - scale;
}

void drawText(Canvas* c, int x, int y, const std::string& s, int scale, bool vertical = false) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Glyph* g = findGlyph(s[i]);
    if (!g) g = findGlyph(' ');
    for (int r = 0; r < 7; ++r)
      for (int col = 0; col < 5; ++col) {
        if (!(g->rows[r] & (0x10 >> col))) continue;
        for (int sy = 0; sy < scale; ++sy)
          for (int sx = 0; sx < scale; ++sx) {
            const int u = static_cast<int>(i) * 6 * scale + col * scale + sx, v = r * scale + sy;
            if (vertical) {
              c->set(x + v, y - u, kBlack);  // reads bottom to top
            } else {
              c->set(x + u, y + v, kBlack);
            }
          }
      }
  }
}

// Perceptually ordered colour map (samples of matplotlib's "inferno", public domain data).
void colourMap(double t, unsigned char out[3]) {
  static const double k[9][3] = {{0, 0, 4},     {31, 12, 72},   {85, 15, 109},  {136, 34, 106}, {186, 54, 85},
                                 {227, 89, 51}, {249, 140, 10}, {249, 201, 50}, {252, 255, 164}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 8.0;
  const int i = std::min(static_cast<int>(t), 7);
  const double f = t - i;
  for (int j = 0; j < 3; ++j) out[j] = static_cast<unsigned char>(std::lround(k[i][j] * (1 - f) + k[i + 1][j] * f));
}

// "Nice" tick step (1, 2, 5 x 10^k) giving about `target` intervals over span.
double niceStep(double span, int target) {
  const double raw = span / std::max(target, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

std::string tickLabel(double v, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 4), std::fabs(v) < step * 1e-6 ? 0.0 : v);
  return buf;
}

}  // namespace

/** @brief PNG layout result: canvas size and where the image lies (for tests). */
struct PngInfo {
  int width = 0, height = 0;  ///< canvas size (pixels)
};

/**
 * @brief Writes a dB image (0 dB at the maximum, floor at -db_range) with the inferno colour map, axes in mm with
 *        ticks and numbers, a colour bar in dB and a title. The plot keeps the grid's aspect ratio (x and z in the
 *        same mm per screen pixel); the plot's longer side is about 600 screen pixels.
 * @param path file @param image amplitudes @param db_range dynamic range (dB) @param title title line
 */
PngInfo writePng(const std::string& path, const TfmImage& image, double db_range, const std::string& title) {
  const ImagingGrid& g = image.grid;
  std::vector<float> db = image.amplitude;
  for (float& v : db)
    if (!std::isfinite(v) || v < 0.0f) v = 0.0f;
  toDecibel(db, static_cast<float>(-db_range));
  // Physical extent of the pixel edges (mm).
  const double dx = g.nx > 1 ? g.dx() : 1e-4, dz = g.nz > 1 ? g.dz() : 1e-4;
  const double x0 = (g.x_min - 0.5 * dx) * 1e3, x1 = (g.x_max + 0.5 * dx) * 1e3;
  const double z0 = (g.z_min - 0.5 * dz) * 1e3, z1 = (g.z_max + 0.5 * dz) * 1e3;
  const double span = std::max(x1 - x0, z1 - z0);
  const double px_per_mm = 600.0 / span;
  const int pw = std::max(40, static_cast<int>(std::lround((x1 - x0) * px_per_mm)));
  const int ph = std::max(40, static_cast<int>(std::lround((z1 - z0) * px_per_mm)));
  const int fs = 2;  // font scale
  const int left = 80, top = 40, right = 110, bottom = 70;
  Canvas c(std::max(left + pw + right, left + textWidth(title, fs) + 10), top + ph + bottom);
  // Image (nearest pixel).
  unsigned char col[3];
  for (int v = 0; v < ph; ++v) {
    const int iz = std::clamp(static_cast<int>((v + 0.5) / ph * g.nz), 0, g.nz - 1);
    for (int u = 0; u < pw; ++u) {
      const int ix = std::clamp(static_cast<int>((u + 0.5) / pw * g.nx), 0, g.nx - 1);
      colourMap(1.0 + db[static_cast<std::size_t>(iz) * g.nx + ix] / db_range, col);
      c.set(left + u, top + v, col);
    }
  }
  // Frame.
  c.fill(left - 1, top - 1, left + pw + 1, top, kBlack);
  c.fill(left - 1, top + ph, left + pw + 1, top + ph + 1, kBlack);
  c.fill(left - 1, top - 1, left, top + ph + 1, kBlack);
  c.fill(left + pw, top - 1, left + pw + 1, top + ph + 1, kBlack);
  // x ticks (bottom).
  const double sx = niceStep(x1 - x0, std::max(2, pw / 90));
  for (double t = std::ceil(x0 / sx - 1e-9) * sx; t <= x1 + 1e-9 * sx; t += sx) {
    const int u = left + static_cast<int>(std::lround((t - x0) * px_per_mm));
    c.fill(u, top + ph, u + 1, top + ph + 6, kBlack);
    const std::string s = tickLabel(t, sx);
    drawText(&c, u - textWidth(s, fs) / 2, top + ph + 10, s, fs);
  }
  const std::string xl = "x (mm)";
  drawText(&c, left + pw / 2 - textWidth(xl, fs) / 2, top + ph + 36, xl, fs);
  // z ticks (left), z down.
  const double sz = niceStep(z1 - z0, std::max(2, ph / 70));
  int widest = 0;
  for (double t = std::ceil(z0 / sz - 1e-9) * sz; t <= z1 + 1e-9 * sz; t += sz) {
    const int v = top + static_cast<int>(std::lround((t - z0) * px_per_mm));
    c.fill(left - 6, v, left, v + 1, kBlack);
    const std::string s = tickLabel(t, sz);
    widest = std::max(widest, textWidth(s, fs));
    drawText(&c, left - 9 - textWidth(s, fs), v - 7 * fs / 2, s, fs);
  }
  const std::string zl = "z (mm)";
  drawText(&c, std::max(2, left - 14 - widest - 7 * fs), top + ph / 2 + textWidth(zl, fs) / 2, zl, fs, true);
  // Colour bar.
  const int bx = left + pw + 20, bw = 18;
  for (int v = 0; v < ph; ++v) {
    colourMap(1.0 - (v + 0.5) / ph, col);
    c.fill(bx, top + v, bx + bw, top + v + 1, col);
  }
  c.fill(bx - 1, top - 1, bx + bw + 1, top, kBlack);
  c.fill(bx - 1, top + ph, bx + bw + 1, top + ph + 1, kBlack);
  c.fill(bx - 1, top - 1, bx, top + ph + 1, kBlack);
  c.fill(bx + bw, top - 1, bx + bw + 1, top + ph + 1, kBlack);
  const double sd = niceStep(db_range, std::max(2, std::min(8, ph / 60)));
  for (double t = 0.0; t <= db_range + 1e-9; t += sd) {
    const int v = top + static_cast<int>(std::lround(t / db_range * ph));
    c.fill(bx + bw, v, bx + bw + 5, v + 1, kBlack);
    drawText(&c, bx + bw + 8, v - 7 * fs / 2, tickLabel(-t, sd), fs);
  }
  drawText(&c, bx + bw + 8, top + ph + 14, "dB", fs);
  drawText(&c, left, 12, title, fs);
  // Encode with libpng's simplified API (no setjmp).
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(c.w);
  png.height = static_cast<png_uint_32>(c.h);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, c.rgb.data(), c.w * 3, nullptr)) {
    const std::string msg = png.message;
    png_image_free(&png);
    throw InputError("cannot create " + path + " (libpng: " + msg + ")");
  }
  return {c.w, c.h};
}

namespace {

std::string pathModelName(CouplingType t) {
  switch (t) {
    case CouplingType::kContact: return "contact";
    case CouplingType::kWedge: return "wedge";
    case CouplingType::kImmersion: return "immersion";
  }
  return "contact";
}

// "contact", "wedge 10 deg (2330 m/s, first element 0.008 m above the surface)", "immersion (1480 m/s, ...)".
std::string pathModelDetail(const Couplant& c) {
  if (c.type == CouplingType::kContact) return "contact";
  std::ostringstream s;
  s << pathModelName(c.type);
  if (c.type == CouplingType::kWedge || c.angle != 0.0) s << " " << c.angle * 180.0 / M_PI << " deg";
  s << " (" << c.velocity << " m/s, first element " << c.height << " m above the surface)";
  return s.str();
}

}  // namespace

/**
 * @brief The whole program: parse, load, image, write. Returns the exit code (0 success, 2 input problem).
 * @param argc argument count @param argv arguments
 */
int run(int argc, char** argv) {
  const auto t_start = std::chrono::steady_clock::now();
  const Options o = parseArgs(argc, argv);
  if (o.help) {
    std::cout << kUsage << kDescription;
    return 0;
  }
  if (!std::ifstream(o.mfmc).good()) throw InputError("MFMC file not found: " + o.mfmc);
  TfmSetupFile sf = loadSetupFile(o.setup);
  const MfmcReader reader(o.mfmc);
  if (reader.sequences().empty()) throw InputError("MFMC: " + o.mfmc + " has no SEQUENCE group");
  if (o.sequence < 0 || o.sequence >= static_cast<int>(reader.sequences().size()))
    throw InputError("--sequence " + std::to_string(o.sequence) + " out of range: the file has " +
                     std::to_string(reader.sequences().size()) + " sequence(s)");
  const MfmcSequence& seq = reader.sequences()[o.sequence];
  if (seq.frames < 1) throw InputError("MFMC: " + seq.path + " holds no frames");
  if (!o.all && o.frame >= seq.frames)
    throw InputError("--frame " + std::to_string(o.frame) + " out of range: " + seq.path + " has " +
                     std::to_string(seq.frames) + " frame(s), 0.." + std::to_string(seq.frames - 1));
  if (seq.laws.empty() || seq.transmit_law.empty() || seq.receive_law.empty())
    throw InputError("MFMC: " + seq.path + " has no FMC laws");
  if (!(seq.time_step > 0.0) || !std::isfinite(seq.time_step) || !std::isfinite(seq.start_time))
    throw InputError("MFMC: " + seq.path + " has an invalid TIME_STEP or START_TIME");
  if (seq.samples < 2) throw InputError("MFMC: " + seq.path + " has fewer than 2 samples per A-scan");
  // Probe: the one the first receive law uses.
  const MfmcLaw& first_rx = seq.laws.at(seq.receive_law[0]);
  const int probe_index = first_rx.probe.empty() ? 0 : first_rx.probe[0];
  if (probe_index < 0 || probe_index >= static_cast<int>(reader.probes().size()))
    throw InputError("MFMC: " + first_rx.path + " references no PROBE group");
  double x_first = 0.0;
  AcousticSetup setup = sf.setup;
  const MfmcProbe& file_probe = reader.probes()[probe_index];
  setup.probe = arrayFromMfmc(file_probe, &x_first);
  const bool contact = setup.couplant.type == CouplingType::kContact;
  const ElementRow row = checkElementRow(file_probe, setup.probe.pitch, contact);
  if (!o.probe.empty()) {
    if (!std::ifstream(o.probe).good()) throw InputError("probe file not found: " + o.probe);
    const LinearArray p = loadProbeFile(o.probe);
    if (p.elements != setup.probe.elements)
      throw InputError("--probe " + o.probe + ": " + std::to_string(p.elements) + " elements, the MFMC probe has " +
                       std::to_string(setup.probe.elements));
    setup.probe = p;
  }
  // The file's first element places the array (contact, wedge and water path alike) unless the setup fixes it.
  if (!sf.couplant_x_offset) setup.couplant.x_offset = x_first;
  const std::string path_model = pathModelName(setup.couplant.type);
  if (!contact && row.flat)
    std::cerr << "tfm_image: WARNING: the file's element positions all lie at z = 0 (flat on the surface, as a "
                 "contact probe's) but the setup "
              << o.setup << " is " << pathModelDetail(setup.couplant) << ": imaged through the " << path_model
              << "; check that the setup matches the data\n";
  if (contact && !row.flat)
    std::cerr << "tfm_image: WARNING: the file's elements lie at z = " << row.z_first
              << " m (off the surface: a wedge or water path?) but the setup " << o.setup
              << " is contact: imaged as if the elements touched the part at z = 0; check that the setup matches "
                 "the data\n";
  // Part velocity of the imaging wave mode: --velocity, else the setup's, else the file's.
  const bool shear = setup.mode == WaveMode::kShear;
  double& mode_velocity = shear ? setup.specimen.c_s : setup.specimen.c_l;
  std::string velocity_source = "setup";
  if (o.velocity > 0.0) {
    mode_velocity = o.velocity;
    velocity_source = "--velocity";
  } else if (o.velocity_from_file || !sf.specimen_velocity) {
    const double file_velocity = shear ? seq.shear_velocity : seq.longitudinal_velocity;
    if (!(file_velocity > 0.0) || !std::isfinite(file_velocity))
      throw InputError("no part velocity: the setup's specimen map gives none and " + seq.path +
                       " has no valid SPECIMEN_VELOCITY (pass --velocity M/S)");
    mode_velocity = file_velocity;
    velocity_source = "file";
  }
  if (setup.specimen.c_s >= setup.specimen.c_l) {  // keep the other mode's velocity consistent (c_s < c_l)
    if (shear) {
      setup.specimen.c_l = setup.specimen.c_s / 0.55;
    } else {
      setup.specimen.c_s = 0.55 * setup.specimen.c_l;
    }
  }
  try {
    setup.validate();
  } catch (const snake_common::OptionsError& e) {
    throw InputError(std::string("setup does not suit the MFMC probe: ") + e.what());
  }
  // Grid.
  const double t_end = seq.start_time + (seq.samples - 1) * seq.time_step;
  const double max_depth = 0.5 * setup.partVelocity() * t_end;
  ImagingGrid grid = sf.tfm.grid;
  if (o.has_grid) {
    grid = o.grid;
  } else if (!gridFits(grid, setup, max_depth)) {
    grid = autoGrid(setup, max_depth);
    std::cerr << "tfm_image: " << (sf.has_tfm ? "the grid of " + o.setup : std::string("the engine's default grid"))
              << " does not fit the " << setup.probe.elements << "-element probe (aperture " << setup.probe.aperture()
              << " m): using x " << grid.x_min << ".." << grid.x_max << " m, z " << grid.z_min << ".." << grid.z_max
              << " m, " << grid.nx << " x " << grid.nz << " pixels (pass --grid to choose)\n";
  }
  if (grid.pixels() > kMaxPixels)
    throw InputError("grid of " + std::to_string(grid.nx) + " x " + std::to_string(grid.nz) + " pixels exceeds the " +
                     std::to_string(kMaxPixels) + "-pixel limit");
  // Band-pass must lie below Nyquist.
  BandPassOptions bp = sf.tfm.band_pass;
  const double nyquist = 0.5 / seq.time_step;
  if (bp.enabled && bp.high + 0.5 * bp.taper >= nyquist) {
    std::cerr << "tfm_image: band-pass above the Nyquist frequency of the file: analytic signal only\n";
    bp.enabled = false;
  }
  TfmOptions topt = sf.tfm;
  topt.grid = grid;
  topt.band_pass = bp;
  if (o.threads >= 0) topt.threads = o.threads;
  if (!o.interpolation.empty())
    topt.interpolation = o.interpolation == "linear" ? TfmInterpolation::kLinear : TfmInterpolation::kNearest;
  if (o.upsample > 0) topt.upsample = o.upsample;
  try {
    topt.validate("tfm");
  } catch (const snake_common::OptionsError& e) {
    throw InputError(std::string("engine options: ") + e.what());
  }
  // Frames.
  std::vector<int> frames;
  if (o.all) {
    for (int f = 0; f < seq.frames; ++f) frames.push_back(f);
  } else {
    frames.push_back(o.frame);
  }
  // The layout is decided from the laws alone (no frame is read twice): a full or a half matrix (completed by
  // reciprocity in readFmc) goes to TfmEngine, anything else to the transmit-law delay-and-sum.
  const MfmcFmcLayout& layout = reader.fmcLayout(o.sequence);
  const bool fmc = layout.matrix != FmcMatrix::kNone;
  const std::string matrix_note = fmc ? layout.describe() : "transmit laws";
  std::unique_ptr<TfmEngine> engine;
  if (fmc) engine = std::make_unique<TfmEngine>(topt);
  const int das_threads =
      std::max(1, topt.threads > 0 ? topt.threads : static_cast<int>(std::thread::hardware_concurrency()));
  if (!fmc && (!o.interpolation.empty() || o.upsample > 0))
    std::cerr << "tfm_image: --interpolation / --upsample apply to FMC data; the transmit-law delay-and-sum "
                 "interpolates linearly on the recorded samples\n";
  // Where the time goes (summary line): once per file (setup: parse, open and index the file, check; delay tables;
  // output) and per frame (read; imaging).
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  const double t_setup = since(t_start);
  double t_read = 0.0, t_delay = 0.0, t_imaging = 0.0;
  std::vector<FrameImage> images;
  for (int f : frames) {
    FrameImage fi;
    fi.frame = f;
    fi.velocity = setup.partVelocity();
    const auto t0 = Clock::now();
    if (fmc) {
      const FmcData data = reader.readFmc(o.sequence, f);
      if (data.txCount() != setup.probe.elements)
        throw InputError("MFMC: FMC of " + std::to_string(data.txCount()) + " elements, probe has " +
                         std::to_string(setup.probe.elements));
      t_read += since(t0);
      fi.image = engine->form(data, setup);
      t_delay += engine->lastTimings().delay_table;
      t_imaging += engine->lastTimings().preprocess + engine->lastTimings().sum;
      fi.method = "fmc-tfm";
    } else {
      const std::vector<float> samples = reader.readFrame(o.sequence, f);
      t_read += since(t0);
      const auto t1 = Clock::now();
      fi.image = lawDelayAndSum(samples, seq, probe_index, setup, grid, bp, das_threads);
      t_imaging += since(t1);
      fi.method = "law-das";
    }
    for (float v : fi.image.amplitude)
      if (!std::isfinite(v)) throw DataError("image of frame " + std::to_string(f) + " is not finite");
    images.push_back(std::move(fi));
  }
  const std::string wave_mode = shear ? "shear" : "longitudinal";
  const std::string interpolation =
      !fmc || topt.interpolation == TfmInterpolation::kLinear ? std::string("linear") : std::string("nearest");
  const int upsample = fmc ? topt.upsample : 1;
  const int threads = fmc ? engine->threads() : das_threads;
  const ImagingNotes notes = {{"path_model", path_model}, {"path_detail", pathModelDetail(setup.couplant)},
                              {"wave_mode", wave_mode},   {"velocity_source", velocity_source},
                              {"matrix", matrix_note},    {"interpolation", interpolation}};
  const auto t_output = Clock::now();
  writeHdf5(o.out + ".h5", images, o.all, notes, upsample);
  for (const FrameImage& fi : images) {
    char suffix[32] = "";
    if (o.all) std::snprintf(suffix, sizeof suffix, "_%04d", fi.frame);
    char title[96];
    std::snprintf(title, sizeof title, "TFM frame %d, c = %.0f m/s, %.0f dB", fi.frame, fi.velocity, o.db_range);
    writePng(o.out + suffix + ".png", fi.image, o.db_range, title);
  }
  const double t_write = since(t_output);
  const double secs = since(t_start);
  std::ostringstream line;
  line << "tfm_image: " << images.size() << " frame(s), "
       << (fmc ? "FMC (TfmEngine)" : "transmit-law delay-and-sum (" + layout.reason + ")") << ", path "
       << pathModelDetail(setup.couplant) << ", " << wave_mode << " " << setup.partVelocity() << " m/s ("
       << velocity_source << "), " << matrix_note;
  if (fmc) line << " (engine " << (topt.matrix == MatrixMode::kHalf ? "half: h_ij + h_ji once" : "full") << ")";
  line << ", interpolation " << interpolation << ", upsample x" << upsample << ", threads " << threads << ", grid x "
       << grid.x_min << ".." << grid.x_max << " m, z " << grid.z_min << ".." << grid.z_max << " m, " << grid.nx << " x "
       << grid.nz << " pixels, " << secs << " s (per file: setup " << t_setup << " s, delay tables " << t_delay
       << " s, output " << t_write << " s; frames: read " << t_read << " s, imaging " << t_imaging << " s) -> " << o.out
       << ".h5";
  std::cout << line.str() << "\n";
  return 0;
}

}  // namespace tools
}  // namespace snake_ut

/** @brief Entry point: exit 0 on success, 2 with a message for any input problem, never an uncaught exception. */
int main(int argc, char** argv) {
  try {
    return snake_ut::tools::run(argc, argv);
  } catch (const snake_ut::tools::UsageError& e) {
    std::cerr << "tfm_image: " << e.what() << "\n" << snake_ut::tools::kUsage << "(tfm_image --help: the options)\n";
    return 2;
  } catch (const snake_ut::tools::InputError& e) {
    std::cerr << "tfm_image: " << e.what() << "\n";
    return 2;
  } catch (const snake_common::OptionsError& e) {
    std::cerr << "tfm_image: bad setup: " << e.what() << "\n";
    return 2;
  } catch (const snake_ut::MfmcError& e) {
    std::cerr << "tfm_image: " << e.what() << "\n";
    return 2;
  } catch (const snake_ut::DataError& e) {
    std::cerr << "tfm_image: data error: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "tfm_image: out of memory (grid or file too large)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "tfm_image: " << e.what() << "\n";
    return 2;
  }
}
