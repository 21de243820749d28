#include "snake_ut/forward_model.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <thread>

#include <boost/random/normal_distribution.hpp>

#include "fftw_lock.h"
#include "options_util.h"
#include "snake_ut/errors.h"
#include "snake_ut/ray_tracing.h"

namespace snake_ut {

using detail::joinKey;
using detail::require;

void ForwardModelOptions::validate(const std::string& p) const {
  require(std::isfinite(sampling_rate) && sampling_rate >= 1e5 && sampling_rate <= 1e10, joinKey(p, "sampling_rate"),
          "must be in [1e5, 1e10] Hz");
  require(samples >= 16 && samples <= 1 << 20, joinKey(p, "samples"), "must be in [16, 2^20]");
  require(std::isfinite(start_time) && start_time >= 0, joinKey(p, "start_time"), "must be >= 0 s");
  require(std::isfinite(noise_rms) && noise_rms >= 0 && noise_rms < 10, joinKey(p, "noise_rms"), "must be in [0, 10)");
  require(std::isfinite(gain_db) && gain_db > -100 && gain_db < 100, joinKey(p, "gain_db"), "must be in (-100, 100)");
  require(bits == 0 || (bits >= 2 && bits <= 16), joinKey(p, "bits"), "must be 0 (float) or in [2, 16]");
  require(std::isfinite(reference_distance) && reference_distance > 0, joinKey(p, "reference_distance"),
          "must be > 0 m");
}

ForwardModelOptions loadForwardModelOptions(const snake_common::OptionsReader& r) {
  ForwardModelOptions o;
  o.sampling_rate = r.get<double>("sampling_rate", o.sampling_rate);
  o.samples = r.get<int>("samples", o.samples);
  o.start_time = r.get<double>("start_time", o.start_time);
  o.front_wall = r.get<bool>("front_wall", o.front_wall);
  o.back_wall = r.get<bool>("back_wall", o.back_wall);
  o.coupling_loss = r.get<bool>("coupling_loss", o.coupling_loss);
  o.noise_rms = r.get<double>("noise_rms", o.noise_rms);
  o.gain_db = r.get<double>("gain_db", o.gain_db);
  o.bits = r.get<int>("bits", o.bits);
  o.seed = r.get<std::uint32_t>("seed", o.seed);
  o.reference_distance = r.get<double>("reference_distance", o.reference_distance);
  detail::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

ForwardModelOptions loadForwardModelOptions(const YAML::Node& node, const std::string& prefix) {
  if (!node.IsDefined() || node.IsNull())
    throw snake_common::OptionsError(snake_common::OptionsErrorKind::kMissing, "", prefix, "missing map");
  const snake_common::OptionsReader r = snake_common::OptionsReader::fromNode(node, "", prefix);
  const ForwardModelOptions o = loadForwardModelOptions(r);
  r.finish();
  return o;
}

ForwardModelOptions loadForwardModelFile(const std::string& path) {
  const snake_common::OptionsReader r = snake_common::OptionsReader::fromFile(path, "forward_model");
  const ForwardModelOptions o = loadForwardModelOptions(r);
  r.finish();
  return o;
}

std::vector<Defect> loadDefects(const snake_common::OptionsReader& parent, const std::string& key) {
  std::vector<Defect> out;
  if (!parent.has(key)) {
    parent.ignore(key);
    return out;
  }
  for (const snake_common::OptionsReader& r : parent.mapList(key)) {
    Defect d;
    d.type = r.getChoice("type",
                         {{"sdh", DefectType::kSideDrilledHole},
                          {"fbh", DefectType::kFlatBottomHole},
                          {"notch", DefectType::kNotch},
                          {"point", DefectType::kPoint}},
                         DefectType::kSideDrilledHole);
    d.position.x = r.get<double>("x");
    d.position.z = r.get<double>("z");
    d.diameter = r.get<double>("diameter", d.diameter);
    d.height = r.get<double>("height", d.height);
    d.amplitude = r.get<double>("amplitude", d.amplitude);
    if (!(std::isfinite(d.position.x) && std::isfinite(d.position.z) && d.position.z > 0))
      r.fail("z", "defect must lie in the part (z > 0)");
    if (!(std::isfinite(d.diameter) && d.diameter > 0 && d.diameter < 1)) r.fail("diameter", "must be in (0, 1) m");
    if (!(std::isfinite(d.height) && d.height > 0 && d.height < 1)) r.fail("height", "must be in (0, 1) m");
    if (!(std::isfinite(d.amplitude) && d.amplitude >= 0)) r.fail("amplitude", "must be >= 0");
    out.push_back(d);
  }
  return out;
}

namespace {

double sinc(double x) { return std::fabs(x) < 1e-9 ? 1.0 : std::sin(x) / x; }

Point2 unit(double x, double z) {
  const double n = std::hypot(x, z);
  return n > 0 ? Point2{x / n, z / n} : Point2{0.0, 1.0};
}

}  // namespace

FmcSimulator::FmcSimulator(const AcousticSetup& setup, const ForwardModelOptions& options)
    : setup_(setup), solver_(setup), options_(options) {
  setup_.validate();
  options_.validate();
  elements_ = setup_.elementPositions();
  const double fc = setup_.probe.centre_frequency;
  // -6 dB full width of the Gaussian amplitude spectrum = bandwidth * fc.
  const double sigma_f = setup_.probe.bandwidth * fc / (2.0 * std::sqrt(2.0 * std::log(2.0)));
  sigma_t_ = 1.0 / (2.0 * M_PI * sigma_f);
  n_fft_ = 2 * options_.samples;  // twice the record so that echo tails do not wrap into it
}

double FmcSimulator::Leg::factor(double ref) const {
  return directivity * transmission / std::sqrt(std::max(r_eff, 1e-6) / ref);
}

FmcSimulator::Leg FmcSimulator::leg(const Point2& e, const Point2& p) const {
  const RayPath r = solver_.trace(e, p);
  Leg l;
  l.time = r.time;
  l.part_length = r.length2;
  const double c2 = setup_.partVelocity();
  const double fc = setup_.probe.centre_frequency;
  const bool contact = setup_.couplant.type == CouplingType::kContact;
  const double c1 = contact ? c2 : setup_.couplant.velocity;
  // Direction leaving the element; the element row is tilted by the wedge angle.
  const Point2 first = contact ? unit(p.x - e.x, p.z - e.z) : unit(r.entry.x - e.x, r.entry.z - e.z);
  const double a = contact ? 0.0 : setup_.couplant.angle;
  const double sin_phi = first.x * std::cos(a) - first.z * std::sin(a);
  l.directivity = sinc(M_PI * setup_.probe.element_width * sin_phi / (c1 / fc));
  l.sin_at_point = (contact ? unit(e.x - p.x, e.z - p.z) : unit(r.entry.x - p.x, r.entry.z - p.z)).x;
  if (contact) {
    l.r_eff = r.length2;
    return l;
  }
  Point2 normal{0.0, 1.0};  // surface normal at the entry point, into the part
  if (!setup_.surface.planar) {
    const Point2& s0 = setup_.surface.points[r.segment];
    const Point2& s1 = setup_.surface.points[r.segment + 1];
    normal = unit(-(s1.z - s0.z), s1.x - s0.x);
    if (normal.z < 0) normal = {-normal.x, -normal.z};
  }
  const Point2 second = unit(p.x - r.entry.x, p.z - r.entry.z);
  const double cos1 = std::max(1e-6, std::fabs(first.x * normal.x + first.z * normal.z));
  const double cos2 = std::max(1e-6, std::fabs(second.x * normal.x + second.z * normal.z));
  const double z1 = setup_.couplant.density * c1, z2 = setup_.specimen.density * c2;
  // Fluid-fluid plane-wave pressure transmission in and out; their product is the same either way.
  const double t12 = 2.0 * z2 * cos1 / (z2 * cos1 + z1 * cos2);
  const double t21 = 2.0 * z1 * cos2 / (z1 * cos2 + z2 * cos1);
  l.transmission = std::sqrt(t12 * t21);
  l.r_eff = r.length1 + r.length2 * (c2 / c1) * (cos1 * cos1) / (cos2 * cos2);
  return l;
}

double FmcSimulator::pointEchoAmplitude(int tx, int rx, const Point2& p) const {
  if (options_.coupling_loss) return 0.0;
  const double ref = options_.reference_distance;
  return leg(elements_[tx], p).factor(ref) * leg(elements_[rx], p).factor(ref);
}

void FmcSimulator::addScatterer(int tx, int rx, const Defect& d, std::vector<Echo>* echoes) const {
  if (options_.coupling_loss) return;
  const double ref = options_.reference_distance;
  const double lambda2 = setup_.partVelocity() / setup_.probe.centre_frequency;
  auto point = [&](const Point2& p, double strength) {
    const Leg a = leg(elements_[tx], p), b = leg(elements_[rx], p);
    return Echo{a.time + b.time, a.factor(ref) * b.factor(ref) * strength * d.amplitude, a.part_length + b.part_length};
  };
  switch (d.type) {
    case DefectType::kPoint:
      echoes->push_back(point(d.position, 1.0));
      break;
    case DefectType::kSideDrilledHole: {
      // High-frequency backscatter of a cylinder of radius a: strength sqrt(a / 2) (relative to r_ref); the
      // echo comes from the face towards the probe, one radius above the centre.
      const double radius = 0.5 * d.diameter;
      echoes->push_back(point({d.position.x, d.position.z - radius}, std::sqrt(radius / (2.0 * ref))));
      break;
    }
    case DefectType::kFlatBottomHole: {
      const Leg a = leg(elements_[tx], d.position), b = leg(elements_[rx], d.position);
      // Kirchhoff strip of width D facing -z: strength D / sqrt(lambda r_ref) times its specular lobe.
      const double strength = d.diameter / std::sqrt(lambda2 * ref) *
                              sinc(M_PI * d.diameter * (a.sin_at_point + b.sin_at_point) / lambda2);
      echoes->push_back(Echo{a.time + b.time, a.factor(ref) * b.factor(ref) * strength * d.amplitude,
                             a.part_length + b.part_length});
      break;
    }
    case DefectType::kNotch: {
      // Corner trap at the foot (grows with the height up to a few wavelengths) and a weak tip diffraction.
      const double corner = std::sqrt(std::min(d.height, 3.0 * lambda2) / (2.0 * ref));
      echoes->push_back(point(d.position, corner));
      echoes->push_back(point({d.position.x, d.position.z - d.height}, 0.1 * corner));
      break;
    }
  }
}

void FmcSimulator::addWalls(int tx, int rx, std::vector<Echo>* echoes) const {
  const double ref = options_.reference_distance;
  const bool contact = setup_.couplant.type == CouplingType::kContact;
  const Point2& a = elements_[tx];
  const Point2& b = elements_[rx];
  if (options_.front_wall && !contact) {
    const double c1 = setup_.couplant.velocity, c2 = setup_.partVelocity();
    const double fc = setup_.probe.centre_frequency;
    const double angle = setup_.couplant.angle;
    auto directivity = [&](const Point2& from, const Point2& to) {
      const Point2 d = unit(to.x - from.x, to.z - from.z);
      return sinc(M_PI * setup_.probe.element_width * (d.x * std::cos(angle) - d.z * std::sin(angle)) / (c1 / fc));
    };
    Point2 q;
    const double t = solver_.reflectionTime(a, b, &q);
    const double z1 = setup_.couplant.density * c1, z2 = setup_.specimen.density * c2;
    const double r = options_.coupling_loss ? -1.0 : (z2 - z1) / (z2 + z1);
    echoes->push_back(Echo{t, r * directivity(a, q) * directivity(b, q) / std::sqrt(t * c1 / ref), 0.0});
  }
  if (options_.back_wall && !options_.coupling_loss) {
    const double thickness = setup_.specimen.thickness;
    // Specular point on z = thickness: minimum of tau_a(x) + tau_b(x), convex for a planar front surface.
    double xb = 0.5 * (a.x + b.x);
    if (!contact) {
      auto total = [&](double x) { return solver_.time(a, {x, thickness}) + solver_.time(b, {x, thickness}); };
      goldenSectionMinimum(total, std::min(a.x, b.x) - 0.01, std::max(a.x, b.x) + 0.01, 1e-10, &xb);
    }
    const Leg la = leg(a, {xb, thickness}), lb = leg(b, {xb, thickness});
    // Image-source spreading over the unfolded path; the wall reflects with R = -1 (steel / air).
    const double amp = -la.directivity * lb.directivity * la.transmission * lb.transmission /
                       std::sqrt((la.r_eff + lb.r_eff) / ref);
    echoes->push_back(Echo{la.time + lb.time, amp, la.part_length + lb.part_length});
  }
}

FmcData FmcSimulator::simulate(const std::vector<Defect>& defects, std::uint32_t frame) const {
  const int E = setup_.probe.elements, N = options_.samples, M = n_fft_;
  const double fs = options_.sampling_rate, fc = setup_.probe.centre_frequency;
  const double df = fs / M;
  // Bins that carry the pulse: |P(f)| above 1e-7 of its peak.
  const double spread_f = 1.0 / (2.0 * M_PI * sigma_t_) * std::sqrt(2.0 * std::log(1e7));
  const int k_lo = std::max(1, static_cast<int>(std::floor((fc - spread_f) / df)));
  const int k_hi = std::min(M / 2 - 1, static_cast<int>(std::ceil((fc + spread_f) / df)));
  std::vector<double> pulse(k_hi + 1, 0.0), alpha(k_hi + 1, 0.0);
  for (int k = k_lo; k <= k_hi; ++k) {
    const double f = k * df;
    const double s2 = 2.0 * M_PI * M_PI * sigma_t_ * sigma_t_;
    pulse[k] = df * sigma_t_ * std::sqrt(2.0 * M_PI) * 0.5 *
               (std::exp(-s2 * (f - fc) * (f - fc)) + std::exp(-s2 * (f + fc) * (f + fc)));
    alpha[k] = setup_.specimen.alpha(f);
  }
  const double exponent = setup_.specimen.attenuation_exponent;
  const bool attenuation_geometric = k_hi > k_lo && (exponent == 0.0 || exponent == 1.0);
  const double gain = std::pow(10.0, options_.gain_db / 20.0);
  const bool quantise = options_.bits > 0;
  const double full = quantise ? std::ldexp(1.0, options_.bits - 1) - 1.0 : 1.0;
  FmcData fmc(E, E, N, fs, options_.start_time, quantise ? SampleFormat::kInt16 : SampleFormat::kFloat32,
              quantise ? 1.0 / full : 1.0);
  const double window = N / fs;
  // Transmitters are shared out between threads; each A-scan row has its own noise stream (seeded by frame and
  // transmitter), so the result does not depend on the number of threads.
  auto rows = [&](int first, int step) {
    double* buf = static_cast<double*>(fftw_malloc(sizeof(double) * M));
    fftw_complex* spec = static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (M / 2 + 1)));
    fftw_plan plan;
    {
      std::lock_guard<std::mutex> lock(detail::fftwPlannerMutex());
      plan = fftw_plan_dft_c2r_1d(M, spec, buf, FFTW_ESTIMATE);
    }
    std::vector<Echo> echoes;
    for (int tx = first; tx < E; tx += step) {
      // Boost's ziggurat normal on a 64-bit Mersenne twister: about 3x faster than std::normal_distribution's polar
      // method, which was half the cost of a frame.
      std::mt19937_64 rng(options_.seed * 2654435761u + 7919u * frame + 104729u * static_cast<std::uint32_t>(tx));
      boost::random::normal_distribution<double> noise(0.0, options_.noise_rms);
      for (int rx = 0; rx < E; ++rx) {
        echoes.clear();
        addWalls(tx, rx, &echoes);
        for (const Defect& d : defects) addScatterer(tx, rx, d, &echoes);
        std::fill(reinterpret_cast<double*>(spec), reinterpret_cast<double*>(spec) + 2 * (M / 2 + 1), 0.0);
        for (const Echo& e : echoes) {
          const double t = e.time - options_.start_time;
          if (t < -6.0 * sigma_t_ || t > window + 6.0 * sigma_t_ || e.amplitude == 0.0) continue;
          // exp(-i 2 pi f t) by recurrence over the bins; with attenuation linear in f (or constant) its factor
          // exp(-alpha(f) L) is a geometric sequence too and joins the recurrence, else it is evaluated per bin.
          if (attenuation_geometric) {
            const double decay = std::exp(-(alpha[k_lo + 1] - alpha[k_lo]) * e.part_length);
            const std::complex<double> step = std::polar(decay, -2.0 * M_PI * df * t);
            std::complex<double> w =
                std::polar(e.amplitude * std::exp(-alpha[k_lo] * e.part_length), -2.0 * M_PI * k_lo * df * t);
            for (int k = k_lo; k <= k_hi; ++k) {
              spec[k][0] += pulse[k] * w.real();
              spec[k][1] += pulse[k] * w.imag();
              w *= step;
            }
          } else {
            const std::complex<double> step_phase = std::polar(1.0, -2.0 * M_PI * df * t);
            std::complex<double> w = std::polar(1.0, -2.0 * M_PI * k_lo * df * t);
            for (int k = k_lo; k <= k_hi; ++k) {
              const double a = e.amplitude * pulse[k] * std::exp(-alpha[k] * e.part_length);
              spec[k][0] += a * w.real();
              spec[k][1] += a * w.imag();
              w *= step_phase;
            }
          }
        }
        fftw_execute(plan);
        if (quantise) {
          int16_t* out = fmc.int16Data() + fmc.index(tx, rx, 0);
          for (int t = 0; t < N; ++t) {
            const double v = std::round((buf[t] + noise(rng)) * gain * full);
            out[t] = static_cast<int16_t>(std::max(-full - 1.0, std::min(full, v)));
          }
        } else {
          float* out = fmc.floatData() + fmc.index(tx, rx, 0);
          for (int t = 0; t < N; ++t) out[t] = static_cast<float>((buf[t] + noise(rng)) * gain);
        }
      }
    }
    {
      std::lock_guard<std::mutex> lock(detail::fftwPlannerMutex());
      fftw_destroy_plan(plan);
    }
    fftw_free(buf);
    fftw_free(spec);
  };
  const int threads = std::max(1, std::min<int>(E, static_cast<int>(std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(rows, t, threads);
  rows(0, threads);
  for (auto& t : pool) t.join();
  return fmc;
}

}  // namespace snake_ut
