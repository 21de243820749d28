/**
 * @file image_analysis.h
 * @brief Measurements on TFM images: peak, -6 dB widths, SNR, profiles (used by tests and the imaging node).
 */
#pragma once

#include "snake_ut/tfm.h"

namespace snake_ut {

/** @brief A located maximum. */
struct ImagePeak {
  int ix = -1, iz = -1;  ///< pixel of the maximum
  double x = 0, z = 0;   ///< sub-pixel position (parabolic fit on the 3 neighbours per axis)
  float value = 0.0f;    ///< amplitude at the pixel
};

/** @brief Maximum within the box [x0, x1] x [z0, z1] (whole image by default). */
ImagePeak findPeak(const TfmImage& image, double x0 = -1e9, double x1 = 1e9, double z0 = -1e9, double z1 = 1e9);

/**
 * @brief Full width where the amplitude along a row (along_x) or column stays above peak * 10^(level_db/20),
 *        by linear interpolation between pixels. @param image image @param peak its maximum
 * @param along_x true: lateral width, false: axial @param level_db e.g. -6 @return width (m)
 */
double widthAt(const TfmImage& image, const ImagePeak& peak, bool along_x, double level_db = -6.0);

/**
 * @brief 20 log10(peak / rms) where rms is taken over pixels of the box [x0,x1]x[z0,z1] farther than
 *        `exclusion` from the peak. @param image image @param peak signal @param exclusion m
 */
double snrDb(const TfmImage& image, const ImagePeak& peak, double exclusion, double x0, double x1, double z0,
             double z1);

/** @brief Amplitudes sampled along the segment a-b (bilinear), n points. */
std::vector<float> profile(const TfmImage& image, const Point2& a, const Point2& b, int n);

}  // namespace snake_ut
