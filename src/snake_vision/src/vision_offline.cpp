// vision_offline: re-runs the registration of a capture from its files alone (the PCD of each view and poses.txt,
// as the capture writes them): every view from its FK pose, options from a vision YAML; writes the registered
// capture (poses.txt with the new registered poses and reasons, merged.pcd) into --out and prints one line per view.
// --decimate N keeps every N-th pixel of every N-th row of each organised view before registering (what
// scripts/record_vision_capture.sh uses to make the small recorded capture of test/data).
// --part-model FILE then runs the capture node's part model on the merged cloud with the capture options of FILE
// (config/vision_capture.yaml's crop box and scan region): segmentation, the surface fit (its RMS and the creases it
// found) and the scan plan, one line per probe pose (position and z axis, world frame) with --plan.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "snake_vision/capture_io.h"
#include "snake_vision/capture_options.h"
#include "snake_vision/capture_ros.h"
#include "snake_vision/part_model.h"
#include "snake_vision/registration.h"
#include "snake_vision/vision_options.h"

namespace {

// The capture node's part model (nodes/capture.cpp) on the registered capture, printed.
void partModel(const snake_vision::RegistrationResult& r, const snake_vision::CaptureNodeOptions& c,
               const snake_vision::VisionOptions& options, bool print_plan) {
  const Eigen::Vector3d viewpoint = r.views[static_cast<std::size_t>(r.reference)].pose.translation();
  const snake_vision::PartSurface p = snake_vision::fitPart(*r.merged, c.part_model.box, options, viewpoint);
  const snake_vision::BSplineSurface& surface = p.surface;
  const snake_vision::FitReport& fit = p.fit;
  const std::vector<Eigen::Vector3d>& part = p.points;
  std::printf("part %zu points, surface %d x %d controls over u [%.4f, %.4f] v [%.4f, %.4f] m, fit RMS %.3f mm\n",
              part.size(), fit.control_u, fit.control_v, surface.uMin(), surface.uMax(), surface.vMin(), surface.vMax(),
              fit.rms * 1e3);
  for (const auto& [name, list] : {std::make_pair("u", &fit.creases_u), std::make_pair("v", &fit.creases_v)}) {
    std::printf("creases along %s:", name);
    for (const double t : *list) std::printf(" %.4f", t);
    std::printf("%s\n", list->empty() ? " none" : " m");
  }
  const snake_vision::ScanPlanResult plan = snake_vision::planOnPart(p, c.part_model.region, options.scan_plan);
  std::printf("scan plan %d points on %zu lines, coverage %.1f %%%s%s%s%s\n", plan.points, plan.lines.size(),
              100.0 * plan.coverage, plan.clipping.empty() ? "" : ": ", plan.clipping.c_str(),
              plan.alignment.empty() ? "" : "; ", plan.alignment.c_str());
  if (!print_plan) return;
  for (const auto& line : plan.lines)
    for (const auto& p : line.points) {
      const Eigen::Vector3d t = p.pose.translation(), z = p.pose.linear().col(2);
      std::printf("probe %d %d u %.5f v %.5f at %.5f %.5f %.5f z %.5f %.5f %.5f\n", p.line, p.index, p.u, p.v, t.x(),
                  t.y(), t.z(), z.x(), z.y(), z.z());
    }
}

}  // namespace

int main(int argc, char** argv) {
  std::string capture_dir, bag, vision = "config/vision.yaml", out, part_model;
  int decimate = 1, number = -1;
  bool print_plan = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--capture" && i + 1 < argc) {
      capture_dir = argv[++i];
    } else if (a == "--bag" && i + 1 < argc) {
      bag = argv[++i];
    } else if (a == "--number" && i + 1 < argc) {
      number = std::atoi(argv[++i]);
    } else if (a == "--vision" && i + 1 < argc) {
      vision = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--decimate" && i + 1 < argc) {
      decimate = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--part-model" && i + 1 < argc) {
      part_model = argv[++i];
    } else if (a == "--plan") {
      print_plan = true;
    } else {
      capture_dir.clear();
      bag.clear();
      break;
    }
  }
  if (capture_dir.empty() == bag.empty()) {
    std::fprintf(stderr,
                 "usage: vision_offline --capture DIR | --bag FILE [--number N] [--vision FILE] [--out DIR] "
                 "[--decimate N] [--part-model "
                 "CAPTURE_YAML [--plan]]\n");
    return 2;
  }
  try {
    const snake_vision::VisionOptions options = snake_vision::loadVisionOptions(vision);
    snake_vision::Capture capture;
    if (!bag.empty()) {
      const std::vector<snake_vision::RecordedCapture> all = snake_vision::readCaptureBag(bag);
      const auto it = std::find_if(all.begin(), all.end(), [&](const auto& c) { return c.number == number; });
      if (number >= 0 && it == all.end()) throw std::runtime_error(bag + ": no capture " + std::to_string(number));
      const snake_vision::RecordedCapture& rec = number >= 0 ? *it : all.back();
      std::printf("%s: capture %d, %zu of %zu views recorded\n", bag.c_str(), rec.number, rec.capture.views.size(),
                  rec.viewpoints);
      capture = rec.capture;
    } else {
      capture = snake_vision::readCapture(capture_dir);
    }
    const snake_vision::Cloud::Ptr recorded = capture.merged;
    if (decimate > 1)
      for (auto& v : capture.views) {
        if (!v.cloud || v.cloud->height <= 1) continue;  // unorganised: kept whole
        snake_vision::Cloud::Ptr d(new snake_vision::Cloud((v.cloud->width + decimate - 1) / decimate,
                                                           (v.cloud->height + decimate - 1) / decimate));
        for (std::uint32_t r = 0; r < d->height; ++r)
          for (std::uint32_t c = 0; c < d->width; ++c) d->at(c, r) = v.cloud->at(c * decimate, r * decimate);
        d->is_dense = false;
        v.cloud = d;
      }
    const snake_vision::RegistrationResult r = snake_vision::registerViews(capture.views, options.registration);
    for (const auto& v : r.views)
      std::printf("%-16s %s%s correction %6.2f mm %5.2f deg overlap %5.1f %% fitness %.3f mm%s%s\n", v.id.c_str(),
                  v.used ? "used" : "LEFT OUT", v.reference ? " (reference)" : "", v.correction_translation * 1e3,
                  v.correction_angle * 180.0 / M_PI, v.overlap * 100.0, v.fitness_rms * 1e3,
                  v.reason.empty() ? "" : ": ", v.reason.c_str());
    std::printf("views used %d of %zu, merged %zu points, %.3f s\n", r.views_used, r.views.size(), r.merged->size(),
                r.filter_s + r.register_s + r.merge_s);
    if (recorded && r.merged) {
      const double worst = snake_vision::farthestFrom(*r.merged, *recorded);
      std::printf("recorded merged cloud %zu points, this one %zu, farthest point %.4f mm from it\n", recorded->size(),
                  r.merged->size(), worst * 1e3);
    }
    if (!out.empty()) {
      snake_vision::applyRegistration(r, &capture);
      snake_vision::writeCapture(out, capture);
    }
    if (!part_model.empty() && r.reference >= 0)
      partModel(r, snake_vision::loadCaptureNodeOptions(part_model), options, print_plan);
    return r.views_used > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vision_offline: %s\n", e.what());
    return 1;
  }
}
