#include "snake_nav/slam.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <mrpt/bayes/CParticleFilter.h>
#include <mrpt/core/Clock.h>
#include <mrpt/maps/CMultiMetricMap.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3DPDF.h>
#include <mrpt/slam/CMetricMapBuilderICP.h>
#include <mrpt/slam/CMonteCarloLocalization2D.h>

namespace snake_nav {

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Pose2 compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.yaw + b.yaw)};
}

Pose2 inverse(const Pose2& a) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, wrapAngle(-a.yaw)};
}

namespace {

// MRPT's scans are symmetric about the sensor's x axis: the asymmetry of [angle_min, angle_max] goes into the
// sensor's yaw.  Ranges outside [range_min, min(range_max, max_range)] or not finite are invalid.
mrpt::obs::CObservation2DRangeScan::Ptr toMrpt(const PlanarScan& scan, double max_range, mrpt::Clock::time_point t) {
  if (scan.ranges.size() < 2) throw std::invalid_argument("snake_nav: a scan needs at least two beams");
  if (!(scan.angle_increment > 0.0)) throw std::invalid_argument("snake_nav: scan angle_increment must be > 0");
  auto obs = mrpt::obs::CObservation2DRangeScan::Create();
  const std::size_t n = scan.ranges.size();
  const double aperture = scan.angle_increment * static_cast<double>(n - 1);
  const double centre = scan.angle_min + 0.5 * aperture;
  const double limit = std::min(scan.range_max, max_range);
  obs->aperture = static_cast<float>(aperture);
  obs->rightToLeft = true;
  obs->maxRange = static_cast<float>(limit);
  obs->stdError = 0.01f;
  obs->sensorPose = mrpt::poses::CPose3D(scan.mount.x, scan.mount.y, 0.0, scan.mount.yaw + centre, 0.0, 0.0);
  obs->sensorLabel = "laser";
  obs->timestamp = t;
  obs->resizeScan(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float r = scan.ranges[i];
    const bool valid = std::isfinite(r) && r >= scan.range_min && r <= limit;
    obs->setScanRange(i, valid ? r : static_cast<float>(limit));
    obs->setScanRangeValidity(i, valid);
  }
  return obs;
}

mrpt::Clock::time_point fakeTime(std::uint64_t n) { return mrpt::Clock::fromDouble(1.0e9 + 0.05 * n); }

// The grid cut to the bounding box of its known cells plus @p margin cells (MRPT grows its grid by whole metres).
GridMap cropToKnown(const GridMap& in, int margin) {
  int i0 = in.width, j0 = in.height, i1 = -1, j1 = -1;
  for (int j = 0; j < in.height; ++j) {
    for (int i = 0; i < in.width; ++i) {
      if (in.at(i, j) == GridMap::kUnknown) continue;
      i0 = std::min(i0, i);
      i1 = std::max(i1, i);
      j0 = std::min(j0, j);
      j1 = std::max(j1, j);
    }
  }
  if (i1 < 0) return in;
  i0 = std::max(0, i0 - margin);
  j0 = std::max(0, j0 - margin);
  i1 = std::min(in.width - 1, i1 + margin);
  j1 = std::min(in.height - 1, j1 + margin);
  GridMap out = in;
  out.width = i1 - i0 + 1;
  out.height = j1 - j0 + 1;
  out.origin_x = in.origin_x + i0 * in.resolution;
  out.origin_y = in.origin_y + j0 * in.resolution;
  out.data.resize(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height));
  for (int j = 0; j < out.height; ++j)
    for (int i = 0; i < out.width; ++i) out.data[static_cast<std::size_t>(i + j * out.width)] = in.at(i + i0, j + j0);
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------- Mapper

struct Mapper::Impl {
  MappingOptions options;
  mrpt::slam::CMetricMapBuilderICP builder;
};

Mapper::Mapper(const MappingOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->options = options;
  auto& b = impl_->builder;
  b.setVerbosityLevel(mrpt::system::LVL_ERROR);
  b.ICP_options.matchAgainstTheGrid = false;  // ICP against the point map; the grid is the product
  b.ICP_options.insertionLinDistance = options.insertion_distance;
  b.ICP_options.insertionAngDistance = options.insertion_angle;
  b.ICP_options.localizationLinDistance = options.match_distance;
  b.ICP_options.localizationAngDistance = options.match_angle;
  b.ICP_options.minICPgoodnessToAccept = options.min_icp_goodness;
  mrpt::maps::CSimplePointsMap::TMapDefinition points;
  points.insertionOpts.minDistBetweenLaserPoints = static_cast<float>(0.5 * options.resolution);
  points.insertionOpts.isPlanarMap = true;
  mrpt::maps::COccupancyGridMap2D::TMapDefinition grid;
  grid.resolution = static_cast<float>(options.resolution);
  grid.min_x = grid.min_y = -5.0f;
  grid.max_x = grid.max_y = 5.0f;
  grid.insertionOpts.maxDistanceInsertion = static_cast<float>(options.max_range);
  b.ICP_options.mapInitializers.push_back(points);
  b.ICP_options.mapInitializers.push_back(grid);
  b.ICP_params.ICP_algorithm = mrpt::slam::icpClassic;
  b.ICP_params.maxIterations = static_cast<unsigned>(options.icp_max_iterations);
  b.ICP_params.thresholdDist = options.icp_threshold_distance;
  b.ICP_params.thresholdAng = options.icp_threshold_angle;
  b.ICP_params.ALFA = 0.5;
  b.ICP_params.smallestThresholdDist = std::min(0.05, options.icp_threshold_distance);
  b.ICP_params.corresponding_points_decimation = 1;
  b.initialize();
}

Mapper::~Mapper() = default;

void Mapper::addScan(const Pose2& odom_T_base, const PlanarScan& scan) {
  const mrpt::Clock::time_point t = fakeTime(scans_);
  auto scan_obs = toMrpt(scan, impl_->options.max_range, t);
  auto odo = mrpt::obs::CObservationOdometry::Create();
  odo->odometry = mrpt::poses::CPose2D(odom_T_base.x, odom_T_base.y, odom_T_base.yaw);
  odo->timestamp = t;
  odo->sensorLabel = "odometry";
  impl_->builder.processObservation(odo);
  impl_->builder.processObservation(scan_obs);
  ++scans_;
}

Pose2 Mapper::pose() const {
  const mrpt::poses::CPose3D p = impl_->builder.getCurrentPoseEstimation()->getMeanVal();
  return {p.x(), p.y(), wrapAngle(p.yaw())};
}

std::size_t Mapper::keyframes() const { return impl_->builder.getCurrentlyBuiltMapSize(); }

GridMap Mapper::map() const {
  GridMap out;
  out.resolution = impl_->options.resolution;
  if (scans_ == 0) return out;
  const auto grid = impl_->builder.getCurrentlyBuiltMetricMap()->mapByClass<mrpt::maps::COccupancyGridMap2D>();
  if (!grid) return out;
  out.width = static_cast<int>(grid->getSizeX());
  out.height = static_cast<int>(grid->getSizeY());
  // MRPT keeps the limits in float, on whole cells: back to the double resolution's multiples.
  out.origin_x = out.resolution * std::round(static_cast<double>(grid->getXMin()) / out.resolution);
  out.origin_y = out.resolution * std::round(static_cast<double>(grid->getYMin()) / out.resolution);
  out.data.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height), GridMap::kUnknown);
  for (int j = 0; j < out.height; ++j) {
    for (int i = 0; i < out.width; ++i) {
      // MRPT keeps the probability of FREE space; trinary as map_server serves a map (thresholds of map_saver).
      const double p_occupied = 1.0 - static_cast<double>(grid->getCell(i, j));
      std::int8_t& cell = out.data[static_cast<std::size_t>(i + j * out.width)];
      if (p_occupied > 0.65) cell = GridMap::kOccupied;
      else if (p_occupied < 0.196) cell = GridMap::kFree;
    }
  }
  return cropToKnown(out, static_cast<int>(std::ceil(0.5 / out.resolution)));
}

// ------------------------------------------------------------------------------------------------------- Localizer

struct Localizer::Impl {
  LocalizationOptions options;
  GridMap map;
  std::vector<std::uint8_t> near_occupied;  // cells within the fit distance of an occupied cell
  mrpt::maps::COccupancyGridMap2D::Ptr grid;
  mrpt::slam::CMonteCarloLocalization2D pdf;
  mrpt::bayes::CParticleFilter pf;
  mrpt::obs::CActionRobotMovement2D::TMotionModelOptions motion;
  std::mt19937_64 rng{7};
  bool have_odom = false;
  Pose2 last_odom;          // odom -> base at the last filter update
  Pose2 map_T_base_update;  // the filter's mean at the last update (map frame)
  int forced = 0;           // forced updates left
  std::uint64_t stamps = 0;

  // The MRPT grid spans [0, W res] x [0, H res]: map coordinates minus the origin (MRPT rounds a grid's limits to
  // whole cells, an arbitrary origin would shift the map).
  Pose2 toGrid(const Pose2& p) const { return {p.x - map.origin_x, p.y - map.origin_y, p.yaw}; }
  Pose2 fromGrid(const Pose2& p) const { return {p.x + map.origin_x, p.y + map.origin_y, p.yaw}; }
};

Localizer::Localizer(const GridMap& map, const LocalizationOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  if (map.width <= 0 || map.height <= 0 ||
      map.data.size() != static_cast<std::size_t>(map.width) * static_cast<std::size_t>(map.height)) {
    throw MapError("Localizer: the map is empty or its data does not match width x height");
  }
  Impl& m = *impl_;
  m.options = options;
  m.map = map;
  m.grid = mrpt::maps::COccupancyGridMap2D::Create();
  const float res = static_cast<float>(map.resolution);
  m.grid->setSize(0.0f, res * static_cast<float>(map.width), 0.0f, res * static_cast<float>(map.height), res, 0.5f);
  const int gw = static_cast<int>(m.grid->getSizeX()), gh = static_cast<int>(m.grid->getSizeY());
  for (int j = 0; j < std::min(gh, map.height); ++j) {
    for (int i = 0; i < std::min(gw, map.width); ++i) {
      const std::int8_t v = map.at(i, j);
      m.grid->setCell(i, j, v < 0 ? 0.5f : 1.0f - static_cast<float>(v) / 100.0f);
    }
  }
  auto& lo = m.grid->likelihoodOptions;
  lo.likelihoodMethod = mrpt::maps::COccupancyGridMap2D::lmLikelihoodField_Thrun;
  lo.LF_stdHit = static_cast<float>(options.likelihood_std_hit);
  lo.LF_maxCorrsDistance = static_cast<float>(options.likelihood_max_distance);
  lo.LF_decimation = static_cast<std::uint32_t>(options.likelihood_decimation);
  lo.LF_maxRange = static_cast<float>(options.max_range);
  lo.LF_zHit = 0.95f;
  lo.LF_zRandom = 0.05f;
  lo.enableLikelihoodCache = true;

  // Cells near an occupied cell (the fitness of a scan): a square dilation by the fit distance.
  const int k = static_cast<int>(std::ceil(options.fitness_distance / map.resolution));
  m.near_occupied.assign(map.data.size(), 0);
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < map.width; ++i) {
      if (map.at(i, j) < 65) continue;
      for (int dj = -k; dj <= k; ++dj) {
        for (int di = -k; di <= k; ++di) {
          const int a = i + di, b = j + dj;
          if (a >= 0 && b >= 0 && a < map.width && b < map.height && di * di + dj * dj <= k * k)
            m.near_occupied[static_cast<std::size_t>(a + b * map.width)] = 1;
        }
      }
    }
  }

  m.pdf.options.metricMap = m.grid;
  m.pdf.options.KLD_params.KLD_minSampleSize = static_cast<unsigned>(options.min_particles);
  m.pdf.options.KLD_params.KLD_maxSampleSize = static_cast<unsigned>(options.max_particles);
  m.pdf.options.KLD_params.KLD_binSize_XY = options.kld_bin_xy;
  m.pdf.options.KLD_params.KLD_binSize_PHI = options.kld_bin_yaw;
  m.pf.m_options.PF_algorithm = mrpt::bayes::CParticleFilter::pfStandardProposal;
  m.pf.m_options.resamplingMethod = mrpt::bayes::CParticleFilter::prMultinomial;  // required by KLD-sampling
  m.pf.m_options.adaptiveSampleSize = true;
  m.pf.m_options.BETA = 0.5;
  m.pf.setVerbosityLevel(mrpt::system::LVL_ERROR);
  m.motion.modelSelection = mrpt::obs::CActionRobotMovement2D::mmGaussian;
  m.motion.gaussianModel = mrpt::obs::CActionRobotMovement2D::TMotionModelOptions::TOptions_GaussianModel(
      options.motion_a1, options.motion_a2, options.motion_a3, options.motion_a4, options.motion_min_std_xy,
      options.motion_min_std_yaw);
}

Localizer::~Localizer() = default;

void Localizer::setPose(const Pose2& map_T_base, double std_xy, double std_yaw) {
  Impl& m = *impl_;
  const Pose2 g = m.toGrid(map_T_base);
  const std::size_t n = static_cast<std::size_t>(m.options.max_particles);
  m.pdf.resetDeterministic(mrpt::math::TPose2D(g.x, g.y, g.yaw), n);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (auto& p : m.pdf.m_particles) {
    p.d = mrpt::math::TPose2D(g.x + std_xy * unit(m.rng), g.y + std_xy * unit(m.rng),
                              wrapAngle(g.yaw + std_yaw * unit(m.rng)));
    p.log_w = 0.0;
  }
  m.map_T_base_update = map_T_base;
  m.forced = m.options.initial_updates;
  m.have_odom = false;
  estimate_.initialised = true;
  estimate_.pose = map_T_base;
  estimate_.std_xy = std_xy;
  estimate_.std_yaw = std_yaw;
  estimate_.covariance = {std_xy * std_xy, 0, 0, 0, std_xy * std_xy, 0, 0, 0, std_yaw * std_yaw};
  estimate_.particles = n;
}

bool Localizer::update(const Pose2& odom_T_base, const PlanarScan& scan) {
  Impl& m = *impl_;
  if (!estimate_.initialised) return false;
  if (!m.have_odom) {
    m.last_odom = odom_T_base;
    m.have_odom = true;
  }
  const Pose2 increment = compose(inverse(m.last_odom), odom_T_base);
  const bool moved = std::hypot(increment.x, increment.y) >= m.options.update_distance ||
                     std::abs(increment.yaw) >= m.options.update_angle;
  if (!moved && m.forced <= 0) {
    estimate_.pose = compose(m.map_T_base_update, increment);
    estimate_.map_T_odom = compose(m.map_T_base_update, inverse(m.last_odom));
    return false;
  }
  mrpt::obs::CActionRobotMovement2D action;
  action.computeFromOdometry(mrpt::poses::CPose2D(increment.x, increment.y, increment.yaw), m.motion);
  action.timestamp = fakeTime(m.stamps);
  mrpt::obs::CActionCollection actions;
  actions.insert(action);
  mrpt::obs::CSensoryFrame frame;
  frame.insert(toMrpt(scan, m.options.max_range, fakeTime(m.stamps)));
  ++m.stamps;
  mrpt::bayes::CParticleFilter::TParticleFilterStats stats;
  m.pf.executeOn(m.pdf, &actions, &frame, &stats);
  if (m.forced > 0) --m.forced;

  const auto [cov, mean] = m.pdf.getCovarianceAndMean();
  m.last_odom = odom_T_base;
  m.map_T_base_update = m.fromGrid({mean.x(), mean.y(), wrapAngle(mean.phi())});
  estimate_.pose = m.map_T_base_update;
  estimate_.map_T_odom = compose(m.map_T_base_update, inverse(m.last_odom));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) estimate_.covariance[static_cast<std::size_t>(3 * r + c)] = cov(r, c);
  const double a = cov(0, 0), b = cov(0, 1), d = cov(1, 1);
  const double lmax = 0.5 * (a + d) + std::sqrt(0.25 * (a - d) * (a - d) + b * b);
  estimate_.std_xy = std::sqrt(std::max(0.0, lmax));
  estimate_.std_yaw = std::sqrt(std::max(0.0, cov(2, 2)));
  estimate_.ess = stats.ESS_beforeResample;
  estimate_.particles = m.pdf.size();
  estimate_.fitness = fitness(estimate_.pose, scan);
  ++estimate_.updates;
  return true;
}

double Localizer::fitness(const Pose2& map_T_base, const PlanarScan& scan) const {
  const Impl& m = *impl_;
  const Pose2 laser = compose(map_T_base, scan.mount);
  const double limit = std::min(scan.range_max, m.options.max_range);
  std::size_t used = 0, fit = 0;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r > limit) continue;
    const double a = laser.yaw + scan.angle_min + scan.angle_increment * static_cast<double>(i);
    const int ci = m.map.column(laser.x + r * std::cos(a)), cj = m.map.row(laser.y + r * std::sin(a));
    ++used;
    if (ci >= 0 && cj >= 0 && ci < m.map.width && cj < m.map.height &&
        m.near_occupied[static_cast<std::size_t>(ci + cj * m.map.width)] != 0)
      ++fit;
  }
  return used == 0 ? 0.0 : static_cast<double>(fit) / static_cast<double>(used);
}

}  // namespace snake_nav
