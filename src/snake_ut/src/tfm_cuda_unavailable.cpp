// TfmEngineCuda where snake_ut was built without CUDA (cmake/cuda.cmake found no CUDA compiler): the same API,
// available() false, form() throws CudaError. Compiled only in that case; src/tfm_cuda.cu is the real backend.
#include <algorithm>
#include <thread>

#include "options_util.h"
#include "snake_ut/errors.h"
#include "snake_ut/tfm_cuda.h"

namespace snake_ut {

namespace {
const char* const kReason = "snake_ut was built without CUDA (no CUDA compiler found when it was configured)";
}  // namespace

struct TfmEngineCuda::Impl {};

TfmEngineCuda::TfmEngineCuda(const TfmOptions& options, int device) : options_(options), device_(device) {
  options_.validate("tfm");
  if (device_ < 0) detail::invalid("device", "must be >= 0");
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads_ = options_.threads > 0 ? options_.threads : hw;
}

TfmEngineCuda::~TfmEngineCuda() = default;

TfmImage TfmEngineCuda::form(const FmcData&, const AcousticSetup&) {
  throw CudaError(std::string("TfmEngineCuda::form: ") + kReason);
}

bool TfmEngineCuda::available() { return false; }

std::string TfmEngineCuda::unavailableReason() { return kReason; }

}  // namespace snake_ut
