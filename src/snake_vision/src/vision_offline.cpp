// vision_offline: re-runs the registration of a capture from its files alone (the PCD of each view and poses.txt,
// as the capture writes them): every view from its FK pose, options from a vision YAML; writes the registered
// capture (poses.txt with the new registered poses and reasons, merged.pcd) into --out and prints one line per view.
// --decimate N keeps every N-th pixel of every N-th row of each organised view before registering (what
// scripts/record_vision_capture.sh uses to make the small recorded capture of test/data).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "snake_vision/capture_io.h"
#include "snake_vision/registration.h"
#include "snake_vision/vision_options.h"

int main(int argc, char** argv) {
  std::string capture_dir, vision = "config/vision.yaml", out;
  int decimate = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--capture" && i + 1 < argc) {
      capture_dir = argv[++i];
    } else if (a == "--vision" && i + 1 < argc) {
      vision = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--decimate" && i + 1 < argc) {
      decimate = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: vision_offline --capture DIR [--vision FILE] [--out DIR] [--decimate N]\n");
      return 2;
    }
  }
  if (capture_dir.empty()) {
    std::fprintf(stderr, "usage: vision_offline --capture DIR [--vision FILE] [--out DIR]\n");
    return 2;
  }
  try {
    const snake_vision::VisionOptions options = snake_vision::loadVisionOptions(vision);
    snake_vision::Capture capture = snake_vision::readCapture(capture_dir);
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
    if (!out.empty()) {
      snake_vision::applyRegistration(r, &capture);
      snake_vision::writeCapture(out, capture);
    }
    return r.views_used > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vision_offline: %s\n", e.what());
    return 1;
  }
}
