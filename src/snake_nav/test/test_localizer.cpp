// Monte-Carlo localisation on a synthetic map: a 10 x 8 m room with a few boxes rasterised into a GridMap, scans
// ray-cast in the same geometry from a known pose (the test's own oracle).  Started 0.15 m / 5 deg off, the filter
// converges to within a few cm and 1 deg, standing and while the base drives; the fitness of the true pose is
// high, of a wrong pose low.  The ICP-SLAM mapper builds a map from such scans along a drive.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "snake_nav/slam.h"

namespace {

struct Box {
  double x0, y0, x1, y1;
};

// The room (inside faces x 0..10, y 0..8, walls 0.1 m thick) and obstacles.
const std::vector<Box>& boxes() {
  static const std::vector<Box> b = {{-0.1, -0.1, 10.1, 0.0}, {-0.1, 8.0, 10.1, 8.1}, {-0.1, -0.1, 0.0, 8.1},
                                     {10.0, -0.1, 10.1, 8.1}, {2.0, 5.0, 3.0, 5.6},   {6.5, 1.0, 7.1, 2.2},
                                     {4.0, 3.0, 4.3, 3.3},    {8.0, 6.0, 9.0, 6.4},   {0.0, 3.9, 1.5, 4.0}};
  return b;
}

bool inside(double x, double y) {
  for (const Box& b : boxes())
    if (x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1) return true;
  return false;
}

snake_nav::GridMap makeMap(double res) {
  snake_nav::GridMap m;
  m.resolution = res;
  // Cell centres on the boxes' faces (all at multiples of 0.05 m): a face's cells straddle it, as the cells of a
  // map built from scans straddle the surfaces the scans hit (no half-cell bias of the likelihood field).
  m.origin_x = -1.0 - 0.5 * res;
  m.origin_y = -1.0 - 0.5 * res;
  m.width = static_cast<int>(12.0 / res);
  m.height = static_cast<int>(10.0 / res);
  m.data.assign(static_cast<std::size_t>(m.width * m.height), snake_nav::GridMap::kUnknown);
  for (int j = 0; j < m.height; ++j) {
    for (int i = 0; i < m.width; ++i) {
      const double x = m.origin_x + (i + 0.5) * res, y = m.origin_y + (j + 0.5) * res;
      const bool in_room = x > 0 && x < 10 && y > 0 && y < 8;
      // A cell is occupied when its centre lies in a box (faces included).
      bool occ = false;
      for (const Box& b : boxes())
        occ = occ || (x > b.x0 - 1e-9 && x < b.x1 + 1e-9 && y > b.y0 - 1e-9 && y < b.y1 + 1e-9);
      m.data[static_cast<std::size_t>(i + j * m.width)] =
          occ ? snake_nav::GridMap::kOccupied : (in_room ? snake_nav::GridMap::kFree : snake_nav::GridMap::kUnknown);
    }
  }
  return m;
}

// Ray-cast scan (marching at 2 mm, then bisection to 0.1 mm) from base pose @p p, 270 deg at 0.5 deg, with noise.
snake_nav::PlanarScan scanFrom(const snake_nav::Pose2& p, std::mt19937_64* rng, double sigma = 0.01) {
  snake_nav::PlanarScan s;
  s.angle_min = -135.0 * M_PI / 180.0;
  s.angle_increment = 0.5 * M_PI / 180.0;
  s.range_min = 0.05;
  s.range_max = 20.0;
  s.mount = {0.25, 0.0, 0.0};
  const snake_nav::Pose2 l = snake_nav::compose(p, s.mount);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int i = 0; i < 541; ++i) {
    const double a = l.yaw + s.angle_min + i * s.angle_increment;
    const double c = std::cos(a), sn = std::sin(a);
    double r = 0.0;
    float out = std::numeric_limits<float>::infinity();
    for (r = 0.002; r < s.range_max; r += 0.002) {
      if (inside(l.x + r * c, l.y + r * sn)) {
        double lo = r - 0.002, hi = r;
        while (hi - lo > 1e-4) {
          const double mid = 0.5 * (lo + hi);
          (inside(l.x + mid * c, l.y + mid * sn) ? hi : lo) = mid;
        }
        out = static_cast<float>(hi + noise(*rng));
        break;
      }
    }
    s.ranges.push_back(out);
  }
  return s;
}

snake_nav::LocalizationOptions options() {
  snake_nav::LocalizationOptions o;
  o.min_particles = 300;
  o.max_particles = 2000;
  return o;
}

double errXY(const snake_nav::Pose2& a, const snake_nav::Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }
double errYawDeg(const snake_nav::Pose2& a, const snake_nav::Pose2& b) {
  return std::abs(snake_nav::wrapAngle(a.yaw - b.yaw)) * 180.0 / M_PI;
}

}  // namespace

TEST(Pose2, ComposeInverse) {
  const snake_nav::Pose2 a{1.0, 2.0, 0.7}, b{-0.3, 0.5, -2.9};
  const snake_nav::Pose2 c = snake_nav::compose(snake_nav::inverse(a), snake_nav::compose(a, b));
  EXPECT_NEAR(c.x, b.x, 1e-12);
  EXPECT_NEAR(c.y, b.y, 1e-12);
  EXPECT_NEAR(c.yaw, b.yaw, 1e-12);
}

TEST(Localizer, ConvergesStandingAndWhileDriving) {
  const snake_nav::GridMap map = makeMap(0.025);
  snake_nav::Localizer loc(map, options());
  std::mt19937_64 rng(3);
  snake_nav::Pose2 truth{3.0, 2.0, 20.0 * M_PI / 180.0};
  // Odometry: the truth seen from an odom frame that is offset (map -> odom is not the identity).
  const snake_nav::Pose2 map_T_odom{0.7, -0.4, 0.3};
  loc.setPose({truth.x + 0.12, truth.y - 0.09, truth.yaw + 5.0 * M_PI / 180.0}, 0.15, 5.0 * M_PI / 180.0);
  const snake_nav::Pose2 wrong{truth.x + 0.12, truth.y - 0.09, truth.yaw + 5.0 * M_PI / 180.0};
  for (int k = 0; k < 12; ++k) {
    loc.update(snake_nav::compose(snake_nav::inverse(map_T_odom), truth), scanFrom(truth, &rng));
  }
  const snake_nav::Localization& e = loc.estimate();
  std::printf(
      "[ figures  ] standing after %llu updates: error %.1f mm %.2f deg, std %.1f mm %.2f deg, fitness %.2f, "
      "%zu particles\n",
      static_cast<unsigned long long>(e.updates), 1e3 * errXY(e.pose, truth), errYawDeg(e.pose, truth), 1e3 * e.std_xy,
      e.std_yaw * 180 / M_PI, e.fitness, e.particles);
  EXPECT_LT(errXY(e.pose, truth), 0.03);
  EXPECT_LT(errYawDeg(e.pose, truth), 1.0);
  EXPECT_GT(e.fitness, 0.9);
  EXPECT_LT(loc.fitness(wrong, scanFrom(truth, &rng)), e.fitness - 0.2);
  EXPECT_NEAR(e.map_T_odom.x, map_T_odom.x, 0.05);
  EXPECT_NEAR(e.map_T_odom.y, map_T_odom.y, 0.05);

  // Drive a curve (0.5 m/s, 0.3 rad/s, 15 Hz scans) with 2 % odometry error; the estimate follows the truth.
  snake_nav::Pose2 odom = snake_nav::compose(snake_nav::inverse(map_T_odom), truth);
  double max_xy = 0.0, max_yaw = 0.0;
  for (int k = 0; k < 150; ++k) {
    const snake_nav::Pose2 step{0.5 / 15.0, 0.0, 0.3 / 15.0};
    truth = snake_nav::compose(truth, step);
    odom = snake_nav::compose(odom, {step.x * 1.02, 0.0, step.yaw * 0.98});
    loc.update(odom, scanFrom(truth, &rng));
    if (k >= 10) {
      max_xy = std::max(max_xy, errXY(loc.estimate().pose, truth));
      max_yaw = std::max(max_yaw, errYawDeg(loc.estimate().pose, truth));
    }
  }
  std::printf("[ figures  ] driving 5 m: max error %.1f mm %.2f deg, %llu updates\n", 1e3 * max_xy, max_yaw,
              static_cast<unsigned long long>(loc.estimate().updates));
  EXPECT_LT(max_xy, 0.05);
  EXPECT_LT(max_yaw, 1.0);
  EXPECT_LT(errXY(loc.estimate().pose, truth), 0.03);
}

TEST(Mapper, BuildsTheRoomAlongADrive) {
  snake_nav::MappingOptions o;
  o.resolution = 0.05;
  snake_nav::Mapper mapper(o);
  std::mt19937_64 rng(5);
  snake_nav::Pose2 truth{1.0, 1.0, 0.0}, odom{0.0, 0.0, 0.0};
  const snake_nav::Pose2 start = truth;
  for (int k = 0; k < 120; ++k) {
    mapper.addScan(odom, scanFrom(truth, &rng));
    const snake_nav::Pose2 step{0.05, 0.0, k < 60 ? 0.0 : 0.02};
    truth = snake_nav::compose(truth, step);
    odom = snake_nav::compose(odom, {step.x * 1.03, 0.0, step.yaw * 1.05});  // 3 % / 5 % odometry error
  }
  mapper.addScan(odom, scanFrom(truth, &rng));
  // The mapper's frame is the start pose: its final pose against the truth seen from the start.
  const snake_nav::Pose2 expected = snake_nav::compose(snake_nav::inverse(start), truth);
  const snake_nav::Pose2 got = mapper.pose();
  std::printf("[ figures  ] mapper after %llu scans (%zu keyframes): pose error %.1f mm %.2f deg (odometry %.1f mm)\n",
              static_cast<unsigned long long>(mapper.scans()), mapper.keyframes(), 1e3 * errXY(got, expected),
              errYawDeg(got, expected), 1e3 * errXY(odom, expected));
  EXPECT_LT(errXY(got, expected), 0.05);
  EXPECT_LT(errYawDeg(got, expected), 1.0);
  const snake_nav::GridMap m = mapper.map();
  ASSERT_GT(m.width, 0);
  // A wall seen from the drive is occupied in the map: the east wall's face x = 10 at y = 2 (map frame = start).
  const snake_nav::Pose2 wall = snake_nav::compose(snake_nav::inverse(start), {10.02, 2.0, 0.0});
  int occupied_near = 0;
  for (int di = -1; di <= 1; ++di) occupied_near += m.at(m.column(wall.x) + di, m.row(wall.y)) >= 65 ? 1 : 0;
  EXPECT_GT(occupied_near, 0);
  const snake_nav::Pose2 free_pt = snake_nav::compose(snake_nav::inverse(start), {5.0, 1.0, 0.0});
  EXPECT_EQ(m.at(m.column(free_pt.x), m.row(free_pt.y)), snake_nav::GridMap::kFree);
}
