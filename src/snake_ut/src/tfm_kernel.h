// Internal: the delay-and-sum inner kernel of TfmEngine, with run-time dispatch between implementations.
#pragma once

#include <cstdint>
#include <string>

namespace snake_ut {
namespace detail {

// Pixels per register block: the kernels keep one block's accumulators in registers while the receivers stream past.
constexpr int kTfmBlock = 8;

struct KernelArgs {
  bool nearest = false;  // true: nearest sample (index (d_i + d_j + 2^15) >> 16); false: linear interpolation
  int elements = 0;
  int tile = 0;                     // pixels per tile (multiple of kTfmBlock)
  bool half = true;                 // sum j >= i only
  int padded_length = 0;            // complex samples per pair buffer
  int pad_front = 0;                // zero samples before sample 0
  const float* analytic = nullptr;  // pairs x padded_length x (re, im)
  const int* pair_index = nullptr;  // [i * E + j] -> pair buffer; consecutive in j for every i
};

// Accumulates sum_ij h_ij(d_i + d_j) for the tile's pixels into re[0..tile), im[0..tile) (overwritten).
// delays: [block][element][kTfmBlock] 16.16 fixed-point sample offsets (block = tile pixels q / kTfmBlock) whose
// pairwise sum is the (non-negative) index into the padded pair buffer, front padding included. The caller
// guarantees padded_length <= 65536, so every pair sum (+ 2^15 for nearest) is below 2^32 and every index fits
// 16 bits (the nearest kernel adds two pixels' delays in one 64-bit register and relies on it).
void sumTile(const KernelArgs& args, const int32_t* delays, float* re, float* im, bool portable);

// "avx2-nearest" / "avx2-fma" or "generic-nearest" / "generic", whichever sumTile uses on this CPU.
std::string tfmKernelName(bool portable, bool nearest);

}  // namespace detail
}  // namespace snake_ut
