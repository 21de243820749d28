// Private HDF5 helpers of snake_ut (src/mfmc.cpp and tools/tfm_image.cpp): an RAII handle and the attribute and
// dataset writers both use. Not installed: callers include it from src/.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

namespace snake_ut {
namespace h5 {

// Closes an HDF5 identifier on scope exit (no-op for a failed, negative one).
class Handle {
 public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

// Throws MfmcError("MFMC: " + what) for a negative status.
void check(herr_t status, const std::string& what);

// Attribute `name` of `obj` holding `value` (memory type `mem_type`) as `file_type`; `dims` empty: a scalar.
void writeAttribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                    const void* value);

// Dataset `name` of `obj` holding `data` as `file_type`; `dims` empty: a scalar.
void writeDataset(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                  const void* data);

}  // namespace h5
}  // namespace snake_ut
