// make bench-vision: registration + merge + segmentation + surface fit of simulated depth views, no ROS master.
// The views are rendered by snake_world's ray-cast camera (the simulator's own camera model and noise) at true
// camera poses around the part; their "FK" poses carry a simulated arm error (a common part of ~20 mm / 0.5 deg and
// a per-view part of ~3 mm / 0.2 deg, as the open-loop arm's errors are mostly systematic). Bad views are added: a
// blinded camera (no points), one looking through the wall's hole (mostly wall), one whose FK pose is 60 mm off.
// Figures against the truth: camera pose errors after registration (with the model's gauge, the reference view's FK
// pose, removed: see docs/algorithms.md), merged cloud and fitted surface against the true surface (ray cast into
// the noise-free scene), normals, the pipe's curvature, the scan plan's coverage and probe normals.
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/console/print.h>

#include "snake_vision/capture_io.h"
#include "snake_vision/part_model.h"
#include "snake_vision/registration.h"
#include "snake_vision/scan_plan.h"
#include "snake_vision/segmentation.h"
#include "snake_vision/surface.h"
#include "snake_vision/vision_options.h"
#include "snake_world/depth_camera.h"
#include "snake_world/ray_scene.h"
#include "snake_world/scene.h"

namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using snake_vision::Cloud;
using snake_vision::PointT;
using Clock = std::chrono::steady_clock;

struct Timer {
  Clock::time_point wall = Clock::now();
  std::clock_t cpu = std::clock();
  double wallS() const { return std::chrono::duration<double>(Clock::now() - wall).count(); }
  double cpuS() const { return static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC; }
};

double deg(double r) { return r * 180.0 / M_PI; }

Isometry3d lookAt(const Vector3d& eye, const Vector3d& target) {
  const Vector3d z = (target - eye).normalized();
  Vector3d x = z.cross(Vector3d::UnitZ());
  x.normalize();
  const Vector3d y = z.cross(x);
  Isometry3d p = Isometry3d::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = y;
  p.linear().col(2) = z;
  p.translation() = eye;
  return p;
}

Isometry3d smallPose(std::mt19937* rng, double t_sigma, double r_sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vector3d t(n(*rng), n(*rng), n(*rng)), r(n(*rng), n(*rng), n(*rng));
  Isometry3d p = Isometry3d::Identity();
  p.translation() = t * t_sigma;
  const Vector3d rv = r * r_sigma;
  if (rv.norm() > 0) p.linear() = Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix();
  return p;
}

Cloud::Ptr toCloud(const snake_world::OrganizedCloud& oc) {
  Cloud::Ptr c(new Cloud(static_cast<std::uint32_t>(oc.width), static_cast<std::uint32_t>(oc.height)));
  for (std::size_t i = 0; i < c->size(); ++i) (*c)[i] = PointT(oc.xyz[3 * i], oc.xyz[3 * i + 1], oc.xyz[3 * i + 2]);
  c->is_dense = false;
  return c;
}

struct Stats {
  double rms = 0, p95 = 0, max = 0;
  std::size_t n = 0;
};
Stats stats(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  double sum = 0;
  for (double& x : v) {
    x = std::fabs(x);
    sum += x * x;
  }
  std::sort(v.begin(), v.end());
  s.rms = std::sqrt(sum / static_cast<double>(v.size()));
  s.p95 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * static_cast<double>(v.size())))];
  s.max = v.back();
  return s;
}

// Distance of @p p from the true part along @p n (ray cast into the noise-free scene from 20 mm outside); false when
// the ray does not meet the specimen within 40 mm. @p normal gets the true normal.
bool trueDistance(const snake_world::RayScene& rs, int specimen_objects, const Vector3d& p, const Vector3d& n,
                  double* d, Vector3d* normal) {
  const double back = 0.02;
  const snake_world::RayHit h = rs.cast(p + back * n, -n, 0.04);
  if (!h.hit || h.object < 0 || h.object >= specimen_objects) return false;
  *d = back - h.distance;  // > 0: p lies outside the true surface
  *normal = h.normal.dot(n) < 0 ? Vector3d(-h.normal) : h.normal;
  return true;
}

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path = "config/scenes/plate_behind_wall.yaml", vision_path = "config/vision.yaml",
              out_path = "bench/results/vision.json", capture_dir;
  bool compare = true, noise = true;
  double knot_spacing = 0, coarse = 0, min_overlap = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_vision: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scene") scene_path = next();
    else if (a == "--vision") vision_path = next();
    else if (a == "--out") out_path = next();
    else if (a == "--capture-dir") capture_dir = next();
    else if (a == "--no-compare") compare = false;
    else if (a == "--no-noise") noise = false;
    else if (a == "--knot-spacing") knot_spacing = std::stod(next());
    else if (a == "--coarse") coarse = std::stod(next());
    else if (a == "--min-overlap") min_overlap = std::stod(next());
    else {
      std::fprintf(
          stderr,
          "usage: bench_vision [--scene FILE] [--vision FILE] [--out JSON] [--capture-dir DIR] [--no-compare]\n");
      return 2;
    }
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  try {
    const snake_world::Scene scene = snake_world::loadScene(scene_path);
    snake_vision::VisionOptions vo = snake_vision::loadVisionOptions(vision_path);
    const bool pipe = scene.specimen.shape == snake_world::SpecimenShape::kPipe;
    const int specimen_objects = scene.specimen.weld.present ? 2 : 1;
    // The region of interest: the part's face towards the robot (-x of the world), at the weld.
    const Isometry3d sp = scene.specimen.pose;
    const Vector3d roi =
        pipe ? Vector3d(sp * Vector3d(0, 0, -scene.specimen.outer_diameter / 2)) : Vector3d(sp.translation());
    const Vector3d out_normal = -Vector3d::UnitX();
    vo.surface.base = pipe ? snake_vision::BaseShape::kCylinder : snake_vision::BaseShape::kPlane;
    if (pipe) vo.surface.axis_hint = sp.linear().col(0);
    if (knot_spacing > 0) {
      vo.surface.knot_spacing = knot_spacing;
      vo.surface.max_control_points = 200;
    }
    if (coarse > 0) vo.registration.coarse_correspondence = coarse;
    if (min_overlap >= 0) vo.registration.min_overlap = min_overlap;

    snake_world::CameraOptions co;
    co.decimation = 2;  // 640 x 360: 70,000-100,000 points of the part's scene per view
    co.threads = 2;
    co.noise = noise;
    snake_world::RayCastCamera camera(scene, co);
    snake_world::RayScene truth_scene(scene);

    // True camera poses: five good views 0.30-0.36 m from the region (the wall / portal frame limits the standoff),
    // spread over +-80 mm and looking at points around it.
    struct Plan {
      std::string id;
      Vector3d eye, target;
      std::string kind;
    };
    const double d0 = pipe ? 0.30 : 0.30;
    std::vector<Plan> plan = {
        {"view_000", roi + out_normal * d0, roi, "good"},
        {"view_001", roi + out_normal * (d0 + 0.03) + Vector3d(0, 0.08, 0.02), roi + Vector3d(0, 0.02, 0), "good"},
        {"view_002", roi + out_normal * (d0 + 0.02) + Vector3d(0, -0.08, -0.03), roi + Vector3d(0, -0.02, 0.01),
         "good"},
        {"view_003", roi + out_normal * (d0 + 0.01) + Vector3d(0, 0.03, 0.07), roi + Vector3d(0, 0, 0.02), "good"},
        {"view_004", roi + out_normal * (d0 + 0.04) + Vector3d(0, -0.04, -0.07), roi + Vector3d(0, 0.01, -0.02),
         "good"},
        {"blinded", roi + out_normal * d0 + Vector3d(0, 0.02, 0), roi, "blinded"},
        {"through_wall", roi + out_normal * 0.65 + Vector3d(0, 0.05, 0.045), roi, "wall"},
        {"shifted_60mm", roi + out_normal * (d0 + 0.02) + Vector3d(0, 0.05, -0.04), roi, "shifted"},
    };
    std::mt19937 rng(20261224);
    const Isometry3d common = smallPose(&rng, 0.020 / std::sqrt(3.0), 0.5 * M_PI / 180 / std::sqrt(3.0));
    std::vector<snake_vision::CapturedView> views;
    std::vector<Isometry3d> truth;
    std::vector<std::string> kinds;
    std::size_t points_sum = 0;
    int good = 0;
    Timer render_t;
    for (const Plan& p : plan) {
      const Isometry3d t = lookAt(p.eye, p.target);
      std::vector<Cloud::ConstPtr> frames;
      for (int f = 0; f < 3; ++f) {  // three frames averaged, as the capture node does
        snake_world::OrganizedCloud oc;
        camera.render(t, &oc);
        frames.push_back(toCloud(oc));
      }
      snake_vision::CapturedView v;
      v.id = p.id;
      v.cloud = snake_vision::averageFrames(frames);
      if (p.kind == "blinded")
        for (auto& q : *v.cloud) q.x = q.y = q.z = std::numeric_limits<float>::quiet_NaN();
      Isometry3d fk = t * common * smallPose(&rng, 0.003 / std::sqrt(3.0), 0.2 * M_PI / 180 / std::sqrt(3.0));
      if (p.kind == "shifted") {
        Isometry3d s = Isometry3d::Identity();
        s.translation() = Vector3d(0.060, 0, 0);  // 60 mm along the camera's x
        fk = fk * s;
      }
      v.fk_pose = fk;
      if (p.kind == "good") {
        points_sum += snake_vision::finitePoints(*v.cloud)->size();
        ++good;
      }
      views.push_back(v);
      truth.push_back(t);
      kinds.push_back(p.kind);
    }
    const double render_s = render_t.wallS();
    const double points_per_view = static_cast<double>(points_sum) / good;

    // ---- the timed pipeline ----
    Timer total;
    Timer reg_t;
    const snake_vision::RegistrationResult reg = snake_vision::registerViews(views, vo.registration);
    const double reg_wall = reg_t.wallS(), reg_cpu = reg_t.cpuS();
    if (reg.reference < 0) throw std::runtime_error("no usable view");
    const Isometry3d gauge = truth[static_cast<std::size_t>(reg.reference)] *
                             reg.views[static_cast<std::size_t>(reg.reference)].pose.inverse();
    // The region box in the model's frame (the operator gives it in the world; the model frame is the reference
    // view's FK frame, so the box goes through the gauge: the bench gives it where the model sees the part).
    snake_vision::CropBox box;
    box.pose = gauge.inverse();
    box.pose.translation() = gauge.inverse() * roi;
    box.pose.linear() = gauge.inverse().linear();
    box.half_extents = pipe ? Vector3d(0.10, 0.20, 0.14) : Vector3d(0.06, 0.19, 0.14);
    Timer seg_t;
    const snake_vision::SegmentationResult seg = snake_vision::segmentPart(*reg.merged, box, vo.segmentation);
    const double seg_wall = seg_t.wallS(), seg_cpu = seg_t.cpuS();
    const std::vector<Vector3d> part = snake_vision::cloudPoints(*seg.part);
    const Vector3d viewpoint = reg.views[static_cast<std::size_t>(reg.reference)].pose.translation();
    Timer fit_t;
    snake_vision::FitReport fit_report;
    const snake_vision::BSplineSurface surface =
        snake_vision::BSplineSurface::fit(part, vo.surface, viewpoint, &fit_report);
    const double fit_wall = fit_t.wallS(), fit_cpu = fit_t.cpuS();
    const double total_wall = total.wallS(), total_cpu = total.cpuS();

    // ---- figures ----
    double reg_err_t = 0, reg_err_a = 0, before_t = 0, before_a = 0, abs_t = 0;
    for (std::size_t i = 0; i < views.size(); ++i) {
      if (kinds[i] != "good") continue;
      const Isometry3d g0 = truth[static_cast<std::size_t>(reg.reference)] *
                            views[static_cast<std::size_t>(reg.reference)].fk_pose.inverse();
      const auto b = snake_vision::poseDifference(g0 * views[i].fk_pose, truth[i]);
      before_t = std::max(before_t, b.first);
      before_a = std::max(before_a, b.second);
      abs_t = std::max(abs_t, snake_vision::poseDifference(views[i].fk_pose, truth[i]).first);
      if (!reg.views[i].used) continue;
      const auto e = snake_vision::poseDifference(gauge * reg.views[i].pose, truth[i]);
      reg_err_t = std::max(reg_err_t, e.first);
      reg_err_a = std::max(reg_err_a, e.second);
    }
    // Merged part cloud against the true surface.
    std::vector<double> cloud_d;
    for (const Vector3d& q : part) {
      const snake_vision::SurfacePoint s = surface.closest(q);
      double d;
      Vector3d n;
      if (trueDistance(truth_scene, specimen_objects, gauge * q, gauge.linear() * s.normal, &d, &n))
        cloud_d.push_back(d);
    }
    // Fitted surface against the true surface: mesh vertices 15 mm inside the part's edges.
    std::vector<double> surf_d, normal_e, normal_e_all;
    // The weld cap meets the face at its toes with a kink (39 deg on the plate's cap) and is narrower than a few
    // knots: the normal figures are of the base metal (2 mm clear of the cap), and given with the cap too.
    const double toe = scene.specimen.weld.present ? scene.specimen.weld.cap_width / 2 : -1.0;
    // Away from the weld cap the true outward normal is analytic: the plate's -z, the pipe's radial direction (the
    // ray-cast normal of the tessellation is used on the cap only).
    auto analyticNormal = [&](const Vector3d& l, Vector3d* n) {
      const double across = pipe ? l.x() : l.y();
      if (toe >= 0 && std::fabs(across) < toe + 0.002) return false;
      const Vector3d nl = pipe ? Vector3d(0, l.y(), l.z()).normalized() : Vector3d(0, 0, -1);
      *n = sp.linear() * nl;
      return true;
    };
    const snake_vision::SurfaceMesh mesh = surface.mesh(0.004);
    const Isometry3d sp_inv = sp.inverse();
    for (std::size_t k = 0; k < mesh.vertices.size(); ++k) {
      const Vector3d w = gauge * mesh.vertices[k];
      const Vector3d l = sp_inv * w;  // specimen frame
      if (!pipe &&
          (std::fabs(l.x()) > scene.specimen.length / 2 - 0.015 || std::fabs(l.y()) > scene.specimen.width / 2 - 0.015))
        continue;
      if (pipe && std::fabs(l.x()) > scene.specimen.length / 2 - 0.015) continue;
      if ((w - roi).norm() > 0.08) continue;  // the figures are of the part around the region of interest
      double d;
      Vector3d n;
      const Vector3d fn = gauge.linear() * mesh.normals[k];
      if (!trueDistance(truth_scene, specimen_objects, w, fn, &d, &n)) continue;
      surf_d.push_back(d);
      const bool base_metal = analyticNormal(l, &n);
      const double e = deg(std::acos(std::clamp(fn.dot(n), -1.0, 1.0)));
      normal_e_all.push_back(e);
      if (base_metal) normal_e.push_back(e);
    }
    // The creases against the true toes: each crease line sampled over +-60 mm along the weld from the region of
    // interest, its distance across the weld from the true toe on its side (the specimen's y on the plate, its x
    // on the pipe).
    double crease_err = 0.0;
    {
      const Vector3d at = surface.base().coordinates(gauge.inverse() * roi);
      for (const auto& [list, along_u] :
           {std::make_pair(&fit_report.creases_u, false), std::make_pair(&fit_report.creases_v, true)})
        for (const double cr : *list)
          for (double t = -0.06; t <= 0.06 + 1e-9; t += 0.01) {
            const Vector3d w =
                along_u ? surface.base().point(at.x() + t, cr, 0.0) : surface.base().point(cr, at.y() + t, 0.0);
            const Vector3d l = sp_inv * (gauge * w);
            crease_err = std::max(crease_err, std::fabs(std::fabs(pipe ? l.x() : l.y()) - toe));
          }
    }
    const Stats cs = stats(cloud_d), ss = stats(surf_d), ns = stats(normal_e), ns_all = stats(normal_e_all);
    double curvature = 0, curvature_err = 0;
    {
      // 40 mm beside the weld (the cap has its own curvature), along the pipe's axis / the plate's weld.
      const snake_vision::SurfacePoint c = surface.closest(gauge.inverse() * (roi + sp.linear().col(0) * 0.04));
      curvature = c.k1;
      if (pipe) curvature_err = std::fabs(c.k1 * scene.specimen.outer_diameter / 2 - 1.0);
    }
    // Scan plan over a 100 x 60 mm region at the weld, lines along the weld.
    snake_vision::ScanRegion region;
    region.id = "weld";
    region.centre = gauge.inverse() * roi;
    region.line_direction = gauge.inverse().linear() * (pipe ? Vector3d(0, 0, 1) : Vector3d(sp.linear().col(0)));
    region.length = 0.10;
    region.width = 0.06;
    Timer plan_t;
    const snake_vision::ScanPlanResult sp_res =
        snake_vision::planScan(surface, region, vo.scan_plan, snake_vision::weldOf(fit_report));
    const double plan_wall = plan_t.wallS();
    double probe_err = 0, probe_err_all = 0;
    Vector3d probe_worst = Vector3d::Zero();  // specimen frame: where the base metal's worst probe normal is
    double toe_margin = 1.0;                  // m: the probe centres' least distance beyond the true toes (< 0: on it)
    for (const auto& line : sp_res.lines)
      for (const auto& pt : line.points) {
        const Vector3d w = gauge * pt.pose.translation();
        if (toe >= 0) {
          const Vector3d l = sp_inv * w;
          toe_margin = std::min(toe_margin, std::fabs(pipe ? l.x() : l.y()) - toe);
        }
        const Vector3d outward = -(gauge.linear() * pt.pose.linear().col(2));
        double d;
        Vector3d n;
        if (!trueDistance(truth_scene, specimen_objects, w, outward, &d, &n)) continue;
        const bool base_metal = analyticNormal(sp_inv * w, &n);
        const double e = deg(std::acos(std::clamp(outward.dot(n), -1.0, 1.0)));
        probe_err_all = std::max(probe_err_all, e);
        if (base_metal && e > probe_err) {
          probe_err = e;
          probe_worst = sp_inv * w;
        }
      }

    // Method comparison on the same views (not timed in total_s).
    std::ostringstream methods;
    if (compare) {
      bool first = true;
      for (auto m : {snake_vision::IcpMethod::kPointToPoint, snake_vision::IcpMethod::kPointToPlane,
                     snake_vision::IcpMethod::kGeneralized}) {
        snake_vision::RegistrationOptions ro = vo.registration;
        ro.method = m;
        Timer t;
        const auto r = snake_vision::registerViews(views, ro);
        const double w = t.wallS(), c = t.cpuS();
        double et = 0, ea = 0;
        int used_good = 0;
        if (r.reference >= 0) {
          const Isometry3d g = truth[static_cast<std::size_t>(r.reference)] *
                               r.views[static_cast<std::size_t>(r.reference)].pose.inverse();
          for (std::size_t i = 0; i < views.size(); ++i) {
            if (kinds[i] != "good" || !r.views[i].used) continue;
            ++used_good;
            const auto e = snake_vision::poseDifference(g * r.views[i].pose, truth[i]);
            et = std::max(et, e.first);
            ea = std::max(ea, e.second);
          }
        }
        char buf[400];
        std::snprintf(buf, sizeof buf,
                      "%s\n    \"%s\": {\"good_views_used\": %d, \"error_max_m\": %.6f, \"error_max_deg\": %.4f, "
                      "\"wall_s\": %.3f, \"cpu_s\": %.3f}",
                      first ? "" : ",", snake_vision::toString(m).c_str(), used_good, et, deg(ea), w, c);
        methods << buf;
        first = false;
      }
    }
    if (!capture_dir.empty()) {
      snake_vision::Capture cap;
      cap.frame = scene.frame;
      cap.views = views;
      snake_vision::applyRegistration(reg, &cap);
      snake_vision::writeCapture(capture_dir, cap);
    }

    double load1 = 0;
    {
      std::ifstream la("/proc/loadavg");
      la >> load1;
    }
    std::ostringstream js;
    char buf[2000];
    js << "{\n";
    std::snprintf(buf, sizeof buf,
                  "  \"scene\": %s,\n  \"method\": \"%s\",\n  \"views\": %zu,\n  \"good_views\": %d,\n"
                  "  \"views_used\": %d,\n  \"points_per_view\": %.0f,\n  \"merged_points\": %zu,\n"
                  "  \"part_points\": %zu,\n  \"render_s\": %.3f,\n",
                  jsonString(scene.name).c_str(), snake_vision::toString(vo.registration.method).c_str(), views.size(),
                  good, reg.views_used, points_per_view, reg.merged->size(), seg.part->size(), render_s);
    js << buf;
    std::snprintf(buf, sizeof buf,
                  "  \"stages_s\": {\"filter\": %.4f, \"registration\": %.4f, \"joint\": %.4f, \"merge\": %.4f, "
                  "\"segmentation\": %.4f, "
                  "\"surface_fit\": %.4f},\n  \"registration_cpu_s\": %.3f,\n  \"segmentation_cpu_s\": %.3f,\n"
                  "  \"surface_fit_cpu_s\": %.3f,\n  \"total_s\": %.3f,\n  \"total_cpu_s\": %.3f,\n"
                  "  \"load_average_1min\": %.2f,\n  \"scan_plan_s\": %.4f,\n  \"joint_steps\": %d,\n",
                  reg.filter_s, reg.register_s, reg.joint_s, reg.merge_s, seg_wall, fit_wall, reg_cpu, seg_cpu, fit_cpu,
                  total_wall, total_cpu, load1, plan_wall, reg.joint_steps);
    js << buf;
    (void)reg_wall;
    std::snprintf(
        buf, sizeof buf,
        "  \"fk_error_max_m\": %.5f,\n  \"before_registration_error_max_m\": %.5f,\n"
        "  \"before_registration_error_max_deg\": %.3f,\n  \"registration_error_max_m\": %.6f,\n"
        "  \"registration_error_max_deg\": %.4f,\n  \"fitness_rms_m\": %.6f,\n"
        "  \"model_rms_m\": %.6f,\n  \"model_p95_m\": %.6f,\n  \"surface_rms_m\": %.6f,\n"
        "  \"surface_p95_m\": %.6f,\n  \"surface_max_m\": %.6f,\n  \"fit_residual_rms_m\": %.6f,\n"
        "  \"normal_error_max_deg\": %.4f,\n  \"normal_error_p95_deg\": %.4f,\n  \"curvature_k1\": %.4f,\n"
        "  \"curvature_error\": %.4f,\n  \"scan_points\": %d,\n  \"scan_coverage\": %.4f,\n"
        "  \"scan_overlap\": %.4f,\n  \"probe_normal_error_max_deg\": %.4f,\n"
        "  \"probe_normal_error_max_deg_with_weld_cap\": %.4f,\n  \"normal_error_max_deg_with_weld_cap\": %.4f,\n"
        "  \"normal_error_p95_deg_with_weld_cap\": %.4f,\n",
        abs_t, before_t, deg(before_a), reg_err_t, deg(reg_err_a), reg.fitness_rms, cs.rms, cs.p95, ss.rms, ss.p95,
        ss.max, fit_report.rms, ns.max, ns.p95, curvature, curvature_err, sp_res.points, sp_res.coverage,
        sp_res.overlap, probe_err, probe_err_all, ns_all.max, ns_all.p95);
    js << buf;
    std::snprintf(buf, sizeof buf, "  \"base_radius_m\": %.5f,\n", surface.base().radius);
    js << buf;
    // Where the worst base-metal probe normal is, in the specimen frame (x along the plate's weld / the pipe's axis).
    std::snprintf(buf, sizeof buf, "  \"probe_normal_error_max_at_specimen_m\": [%.5f, %.5f, %.5f],\n", probe_worst.x(),
                  probe_worst.y(), probe_worst.z());
    js << buf;
    std::snprintf(buf, sizeof buf, "  \"crease_toe_error_max_m\": %.5f,\n", crease_err);
    js << buf;
    // The raster on the weld: how it was aligned, and how far beside the true cap its probe centres stay.
    std::snprintf(buf, sizeof buf, "  \"scan_toe_margin_min_m\": %.5f,\n", toe >= 0 ? toe_margin : -1.0);
    js << buf << "  \"scan_alignment\": " << jsonString(sp_res.alignment) << ",\n";
    // The creases the fit found (weld toes: C0 lines), in the surface's (u, v) parameters.
    for (const auto& [name, list] :
         {std::make_pair("creases_u_m", &fit_report.creases_u), std::make_pair("creases_v_m", &fit_report.creases_v)}) {
      js << "  \"" << name << "\": [";
      for (std::size_t i = 0; i < list->size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%.5f", i ? ", " : "", (*list)[i]);
        js << buf;
      }
      js << "],\n";
    }
    js << "  \"segmentation_removed\": [";
    for (std::size_t i = 0; i < seg.removed.size(); ++i) js << (i ? ", " : "") << jsonString(seg.removed[i]);
    js << "],\n  \"per_view\": [";
    for (std::size_t i = 0; i < reg.views.size(); ++i) {
      const auto& v = reg.views[i];
      const auto e = snake_vision::poseDifference(gauge * v.pose, truth[i]);
      // The error in the specimen's axes (plate: x along the weld, z the normal; pipe: x along the axis): the
      // camera's position error and the rotation vector of registered x true^-1.
      const Isometry3d d = gauge * v.pose * truth[i].inverse();
      const Vector3d et = sp.linear().transpose() * (Vector3d((gauge * v.pose).translation()) - truth[i].translation());
      const Eigen::AngleAxisd aa(d.rotation());
      const Vector3d er = sp.linear().transpose() * (aa.axis() * deg(aa.angle()));
      char axes[200];
      std::snprintf(axes, sizeof axes, "[%.6f, %.6f, %.6f], \"error_rotation_specimen_deg\": [%.4f, %.4f, %.4f]",
                    et.x(), et.y(), et.z(), er.x(), er.y(), er.z());
      std::snprintf(
          buf, sizeof buf,
          "%s\n    {\"id\": \"%s\", \"kind\": \"%s\", \"used\": %s, \"reference\": %s, \"points\": %zu, "
          "\"points_used\": %zu, \"correction_m\": %.5f, \"correction_deg\": %.3f, \"overlap\": %.3f, "
          "\"fitness_rms_m\": %.6f, \"error_m\": %.6f, \"error_deg\": %.4f, \"error_specimen_m\": %s, \"reason\": %s}",
          i ? "," : "", v.id.c_str(), kinds[i].c_str(), v.used ? "true" : "false", v.reference ? "true" : "false",
          v.points, v.points_used, v.correction_translation, deg(v.correction_angle), v.overlap, v.fitness_rms,
          v.used ? e.first : -1.0, v.used ? deg(e.second) : -1.0, axes, jsonString(v.reason).c_str());
      js << buf;
    }
    js << "\n  ]";
    if (compare) js << ",\n  \"methods\": {" << methods.str() << "\n  }";
    js << "\n}\n";
    std::ofstream f(out_path);
    if (!f) throw std::runtime_error("cannot write " + out_path);
    f << js.str();
    std::printf("%s", js.str().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_vision: %s\n", e.what());
    return 1;
  }
}
