#include "snake_inspection/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace snake_inspection {

namespace {

constexpr int kLeft = 78, kRight = 120, kTop = 40, kBottom = 56;
const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kNoData(205, 205, 205);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

/** A round tick step (m) giving about 6 ticks over @p span (m). */
double tickStep(double span) {
  const double steps[] = {0.5e-3, 1e-3, 2e-3, 5e-3, 10e-3, 20e-3, 50e-3, 100e-3, 200e-3};
  for (double s : steps)
    if (span / s <= 8.0) return s;
  return 500e-3;
}

std::string mm(double m) {
  char b[32];
  const double v = std::abs(m) < 1e-9 ? 0.0 : m * 1e3;  // no "-0"
  std::snprintf(b, sizeof b, std::abs(v - std::round(v)) < 1e-6 ? "%.0f" : "%.1f", v);
  return b;
}

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.45, int align = 0,
          const cv::Scalar& colour = kInk) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  if (align == 1) p.x -= sz.width / 2;  // centred
  if (align == 2) p.x -= sz.width;      // right
  cv::putText(img, s, p, kFont, scale, colour, 1, cv::LINE_AA);
}

/** Plot frame: the pixel of map coordinate (u, v). */
struct Frame {
  int x0, y0, w, h;  // plot area (px)
  double u_lo, u_hi, v_lo, v_hi;
  bool v_up;
  cv::Point at(double u, double v) const {
    const double fx = (u - u_lo) / (u_hi - u_lo), fy = (v - v_lo) / (v_hi - v_lo);
    return {x0 + static_cast<int>(std::lround(fx * w)),
            v_up ? y0 + h - static_cast<int>(std::lround(fy * h)) : y0 + static_cast<int>(std::lround(fy * h))};
  }
};

Frame layout(const Map2& map, int target_width, bool v_up, double* scale) {
  // Equal mm per pixel on both axes: the plot is target_width wide unless that makes it taller than 560 px.
  double s = static_cast<double>(target_width) / std::max(1, map.cols);
  if (map.rows * s > 560.0) s = 560.0 / map.rows;
  *scale = s;
  Frame f;
  f.x0 = kLeft;
  f.y0 = kTop;
  f.w = std::max(1, static_cast<int>(std::lround(map.cols * s)));
  f.h = std::max(1, static_cast<int>(std::lround(map.rows * s)));
  f.u_lo = map.u0 - 0.5 * map.du;
  f.u_hi = map.u0 + (map.cols - 0.5) * map.du;
  f.v_lo = map.v0 - 0.5 * map.dv;
  f.v_hi = map.v0 + (map.rows - 0.5) * map.dv;
  f.v_up = v_up;
  return f;
}

void axes(cv::Mat& img, const Frame& f, const Map2& map, double u_offset, const std::string& title) {
  cv::rectangle(img, {f.x0 - 1, f.y0 - 1}, {f.x0 + f.w, f.y0 + f.h}, kInk, 1);
  text(img, title, {f.x0, f.y0 - 14}, 0.55);
  const double us = tickStep(f.u_hi - f.u_lo);
  for (double u = std::ceil((f.u_lo + u_offset) / us) * us; u <= f.u_hi + u_offset + 1e-12; u += us) {
    const cv::Point p = f.at(u - u_offset, f.v_up ? f.v_lo : f.v_hi);
    cv::line(img, {p.x, f.y0 + f.h}, {p.x, f.y0 + f.h + 5}, kInk);
    text(img, mm(u), {p.x, f.y0 + f.h + 20}, 0.42, 1);
  }
  text(img, map.u_label + " (mm)", {f.x0 + f.w / 2, f.y0 + f.h + 42}, 0.47, 1);
  const double vs = tickStep(f.v_hi - f.v_lo);
  for (double v = std::ceil(f.v_lo / vs) * vs; v <= f.v_hi + 1e-12; v += vs) {
    const cv::Point p = f.at(f.u_lo, v);
    cv::line(img, {f.x0 - 6, p.y}, {f.x0 - 1, p.y}, kInk);
    text(img, mm(v), {f.x0 - 9, p.y + 5}, 0.42, 2);
  }
  // The v label, written vertically (rotated text rendered then turned).
  const std::string vl = map.v_label + " (mm)";
  int base = 0;
  const cv::Size sz = cv::getTextSize(vl, kFont, 0.47, 1, &base);
  cv::Mat t(sz.height + base + 4, sz.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(t, vl, {2, sz.height + 1}, kFont, 0.47, kInk, 1, cv::LINE_AA);
  cv::rotate(t, t, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int yy = std::max(0, f.y0 + f.h / 2 - t.rows / 2);
  if (yy + t.rows <= img.rows && 4 + t.cols <= img.cols) t.copyTo(img(cv::Rect(4, yy, t.cols, t.rows)));
}

}  // namespace

void writeMapPng(const std::string& path, const Map2& map, const FigureStyle& style,
                 const std::vector<FigureMarker>& markers) {
  if (map.cols <= 0 || map.rows <= 0) throw std::runtime_error("figure " + path + ": empty map");
  double s = 1;
  const Frame f = layout(map, style.target_width, style.v_up, &s);
  int base = 0;
  const int title_w = cv::getTextSize(style.title, kFont, 0.55, 1, &base).width;
  const int bar_h = std::max(120, std::min(f.h, 320));
  cv::Mat img(std::max(f.h, bar_h + 24) + kTop + kBottom, std::max(f.w + kLeft + kRight, kLeft + title_w + 10), CV_8UC3,
              cv::Scalar(255, 255, 255));
  // Cells in dB -> 8 bit -> jet; no data grey.
  cv::Mat grey(map.rows, map.cols, CV_8UC1), mask(map.rows, map.cols, CV_8UC1);
  const double range = std::max(1.0, style.dynamic_range_db);
  for (int r = 0; r < map.rows; ++r)
    for (int c = 0; c < map.cols; ++c) {
      const float v = map.at(c, r);
      const int rr = style.v_up ? map.rows - 1 - r : r;
      mask.at<unsigned char>(rr, c) = std::isnan(v) ? 0 : 255;
      double db = v > 0 ? 20.0 * std::log10(v / style.reference_amplitude) : -range;
      db = std::clamp(db, -range, 0.0);
      grey.at<unsigned char>(rr, c) = static_cast<unsigned char>(std::lround(255.0 * (db + range) / range));
    }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_JET);
  colour.setTo(kNoData, mask == 0);
  cv::Mat big;
  cv::resize(colour, big, cv::Size(f.w, f.h), 0, 0, cv::INTER_NEAREST);
  big.copyTo(img(cv::Rect(f.x0, f.y0, f.w, f.h)));
  axes(img, f, map, style.u_offset, style.title);
  for (const FigureMarker& m : markers) {
    cv::Point a = f.at(m.u_min - 0.5 * map.du, m.v_min - 0.5 * map.dv);
    cv::Point b = f.at(m.u_max + 0.5 * map.du, m.v_max + 0.5 * map.dv);
    cv::rectangle(img, a, b, cv::Scalar(255, 255, 255), 2);
    cv::rectangle(img, a, b, cv::Scalar(0, 0, 0), 1);
    const cv::Point top(std::max(a.x, b.x) + 3, std::min(a.y, b.y) + 2);
    text(img, m.label, {top.x + 1, top.y + 11}, 0.5, 0, cv::Scalar(255, 255, 255));
    text(img, m.label, top + cv::Point(0, 10), 0.5);
  }
  // Colour bar.
  const int bx = f.x0 + f.w + 22, bw = 16, bh = bar_h;
  for (int y = 0; y < bh; ++y) {
    cv::Mat one(1, 1, CV_8UC1, cv::Scalar(static_cast<int>(std::lround(255.0 * (bh - 1 - y) / (bh - 1)))));
    cv::Mat oc;
    cv::applyColorMap(one, oc, cv::COLORMAP_JET);
    cv::line(img, {bx, f.y0 + y}, {bx + bw, f.y0 + y}, oc.at<cv::Vec3b>(0, 0));
  }
  cv::rectangle(img, {bx - 1, f.y0 - 1}, {bx + bw + 1, f.y0 + bh}, kInk);
  const double step = range > 30 ? 10.0 : 5.0;
  for (double db = 0.0; db >= -range - 1e-9; db -= step) {
    const int y = f.y0 + static_cast<int>(std::lround(-db / range * (bh - 1)));
    cv::line(img, {bx + bw + 1, y}, {bx + bw + 5, y}, kInk);
    char b[16];
    std::snprintf(b, sizeof b, "%.0f", db);
    text(img, b, {bx + bw + 8, y + 5}, 0.42);
  }
  text(img, "dB", {bx, f.y0 + bh + 18}, 0.45);
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write figure " + path);
}

void writeCoveragePng(const std::string& path, const CoverageMap& coverage, const std::string& title) {
  const Map2& map = coverage.geometry;
  if (map.cols <= 0 || map.rows <= 0) throw std::runtime_error("figure " + path + ": empty coverage map");
  double s = 1;
  const Frame f = layout(map, 720, true, &s);
  cv::Mat img(std::max(f.h, 80) + kTop + kBottom, f.w + kLeft + kRight + 40, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Vec3b colours[] = {{255, 255, 255}, {90, 180, 60}, {40, 150, 245}, {60, 60, 220}};
  cv::Mat small(map.rows, map.cols, CV_8UC3);
  for (int r = 0; r < map.rows; ++r)
    for (int c = 0; c < map.cols; ++c)
      small.at<cv::Vec3b>(map.rows - 1 - r, c) =
          colours[static_cast<int>(coverage.state[static_cast<std::size_t>(r) * map.cols + c])];
  cv::Mat big;
  cv::resize(small, big, cv::Size(f.w, f.h), 0, 0, cv::INTER_NEAREST);
  big.copyTo(img(cv::Rect(f.x0, f.y0, f.w, f.h)));
  axes(img, f, map, 0.0, title);
  const char* names[] = {"outside", "scanned", "uncoupled", "not reached"};
  for (int k = 1; k <= 3; ++k) {
    const int y = f.y0 + 10 + (k - 1) * 24;
    cv::rectangle(img, {f.x0 + f.w + 14, y - 10}, {f.x0 + f.w + 28, y + 4}, cv::Scalar(colours[k]), cv::FILLED);
    cv::rectangle(img, {f.x0 + f.w + 14, y - 10}, {f.x0 + f.w + 28, y + 4}, kInk);
    text(img, names[k], {f.x0 + f.w + 34, y + 3}, 0.42);
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error("cannot write figure " + path);
}

}  // namespace snake_inspection
