#include "snake_ut/mfmc.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "hdf5_util.h"

namespace snake_ut {

namespace h5 {

void check(herr_t status, const std::string& what) {
  if (status < 0) throw MfmcError("MFMC: " + what);
}

namespace {
Handle dataspace(const std::vector<hsize_t>& d) {
  return Handle(d.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr),
                H5Sclose);
}
}  // namespace

void writeAttribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                    const void* value) {
  const Handle space = dataspace(dims);
  const Handle attr(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) throw MfmcError(std::string("MFMC: cannot create attribute ") + name);
  check(H5Awrite(attr.get(), mem_type, value), std::string("writing attribute ") + name);
}

void writeDataset(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, const std::vector<hsize_t>& dims,
                  const void* data) {
  const Handle space = dataspace(dims);
  const Handle ds(H5Dcreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw MfmcError(std::string("MFMC: cannot create ") + name);
  check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), std::string("writing ") + name);
}

}  // namespace h5

namespace {

static_assert(sizeof(hid_t) == sizeof(std::int64_t), "hid_t is stored as int64_t");

using h5::check;
using h5::Handle;
using h5::writeDataset;

// Reads a string attribute (variable or fixed length); "" when absent or not a string.
std::string stringAttribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return "";
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return "";
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) < 1) return "";
  std::string s;
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    // A (1,) array of strings as well as a scalar: read them all, keep the first.
    std::vector<char*> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())), nullptr);
    check(H5Aread(attr.get(), mem.get(), values.data()), std::string("reading attribute ") + name);
    s = values[0] ? values[0] : "";
    H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, values.data());
  } else {
    // Fixed length: read the stored bytes unconverted (the memory type is the file's own), so no padding rule can
    // drop a character. A null-terminated string that fills its size (MATLAB's, C writers' strlen-sized types)
    // and a null-padded one that fills it (h5py's) both keep their last character; a null ends the string early.
    const std::size_t size = H5Tget_size(type.get());
    std::vector<char> bytes(size * static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())), '\0');
    Handle mem(H5Tcopy(type.get()), H5Tclose);
    check(H5Aread(attr.get(), mem.get(), bytes.data()), std::string("reading attribute ") + name);
    s.assign(bytes.data(), size);
    s.resize(std::min(s.size(), s.find('\0')));
  }
  return s.substr(0, s.find_last_not_of(' ') + 1);  // space-padded (Fortran) strings too
}

// Numeric attribute or dataset contents as doubles (scalar or any shape, flattened).
std::vector<double> readDoubles(hid_t obj, const char* name, bool attribute, bool required) {
  const bool exists = attribute ? H5Aexists(obj, name) > 0 : H5Lexists(obj, name, H5P_DEFAULT) > 0;
  if (!exists) {
    if (required) throw MfmcError(std::string("MFMC: missing ") + name);
    return {};
  }
  Handle h(attribute ? H5Aopen(obj, name, H5P_DEFAULT) : H5Dopen2(obj, name, H5P_DEFAULT),
           attribute ? H5Aclose : H5Dclose);
  if (!h.ok()) throw MfmcError(std::string("MFMC: cannot open ") + name);
  Handle space(attribute ? H5Aget_space(h.get()) : H5Dget_space(h.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<double> v(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (n > 0) {
    check(attribute ? H5Aread(h.get(), H5T_NATIVE_DOUBLE, v.data())
                    : H5Dread(h.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          std::string("reading ") + name);
  }
  return v;
}

// A value given as an attribute or as a dataset of the group (files differ).
std::vector<double> attributeOrDataset(hid_t obj, const char* name, bool required) {
  return readDoubles(obj, name, H5Aexists(obj, name) > 0, required);
}

double scalar(hid_t obj, const char* name, bool attribute) {
  const std::vector<double> v = readDoubles(obj, name, attribute, true);
  if (v.empty()) throw MfmcError(std::string("MFMC: empty ") + name);
  return v[0];
}

// A required single value given as an attribute or as a dataset of the group.
double scalarAttributeOrDataset(hid_t obj, const char* name) { return scalar(obj, name, H5Aexists(obj, name) > 0); }

std::vector<hsize_t> dims(hid_t dataset) {
  Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> d(std::max(rank, 0));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  return d;
}

std::vector<Vec3> triples(const std::vector<double>& v) {
  std::vector<Vec3> out(v.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return out;
}

// Every group of the file with a TYPE attribute, found wherever it sits (the specification lets MFMC groups lie
// at any depth and be found by TYPE, not by name or place). Each object is listed once, however many links lead
// to it, under the first path in name order; the object's file address is what references resolve to.
struct TypedGroup {
  std::string path;  ///< absolute path
  std::string type;  ///< TYPE attribute
};

class GroupIndex {
 public:
  explicit GroupIndex(hid_t file) : file_(file) {
    Handle root(H5Gopen2(file, "/", H5P_DEFAULT), H5Gclose);
    check(H5Ovisit2(root.get(), H5_INDEX_NAME, H5_ITER_INC, &GroupIndex::visit, this, H5O_INFO_BASIC),
          "listing the file's groups");
  }

  // Groups of one TYPE, in name order of their paths.
  std::vector<std::string> ofType(const std::string& type) const {
    std::vector<std::string> out;
    for (const auto& [addr, g] : by_address_) {
      (void)addr;
      if (g.type == type) out.push_back(g.path);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  // Resolves the object references of dataset `name` in `obj` to absolute paths of typed groups. Each distinct
  // reference is dereferenced once for the whole file (a 64-element FMC holds 8,192 law references to 64 laws, and
  // its 64 laws as many references to one probe). Throws MfmcError naming the dataset and index for a dangling
  // reference or one to an object that is not a group of type `type`.
  std::vector<std::string> references(hid_t obj, const std::string& owner, const char* name, const std::string& type) {
    if (H5Lexists(obj, name, H5P_DEFAULT) <= 0) return {};
    Handle ds(H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose);
    if (!ds.ok()) throw MfmcError("MFMC: cannot open " + owner + "/" + name);
    Handle file_type(H5Dget_type(ds.get()), H5Tclose);
    if (H5Tget_class(file_type.get()) != H5T_REFERENCE)
      throw MfmcError("MFMC: " + owner + "/" + name + " does not hold object references");
    Handle space(H5Dget_space(ds.get()), H5Sclose);
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    std::vector<hobj_ref_t> refs(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
    if (n > 0) check(H5Dread(ds.get(), H5T_STD_REF_OBJ, H5S_ALL, H5S_ALL, H5P_DEFAULT, refs.data()), name);
    std::vector<std::string> out;
    out.reserve(refs.size());
    const auto where = [&](std::size_t k) { return owner + "/" + name + "[" + std::to_string(k) + "]"; };
    for (std::size_t k = 0; k < refs.size(); ++k) {
      auto it = targets_.find(refs[k]);
      if (it == targets_.end()) it = targets_.emplace(refs[k], target(&refs[k], where(k), type)).first;
      if (it->second->type != type)
        throw MfmcError("MFMC: " + where(k) + " points to " + it->second->path + " of TYPE '" + it->second->type +
                        "', expected a " + type + " group");
      out.push_back(it->second->path);
    }
    return out;
  }

 private:
  static herr_t visit(hid_t obj, const char* name, const H5O_info_t* info, void* self_ptr) {
    auto* self = static_cast<GroupIndex*>(self_ptr);
    if (info->type != H5O_TYPE_GROUP) return 0;
    Handle g(H5Gopen2(obj, name, H5P_DEFAULT), H5Gclose);
    if (!g.ok()) return 0;
    const std::string type = stringAttribute(g.get(), "TYPE");
    if (type.empty()) return 0;
    const std::string path = std::string(name) == "." ? "/" : "/" + std::string(name);
    self->by_address_.emplace(info->addr, TypedGroup{path, type});
    return 0;
  }

  static haddr_t address(hid_t obj) {
    H5O_info_t oi;
    check(H5Oget_info2(obj, &oi, H5O_INFO_BASIC), "reading an object header");
    return oi.addr;
  }

  // The typed group a reference points to (dereferenced here, once per distinct reference).
  const TypedGroup* target(hobj_ref_t* ref, const std::string& where, const std::string& type) const {
    Handle target(H5Rdereference2(file_, H5P_DEFAULT, H5R_OBJECT, ref), H5Oclose);
    if (!target.ok()) throw MfmcError("MFMC: dangling reference in " + where);
    const auto it = by_address_.find(address(target.get()));
    if (it == by_address_.end())
      throw MfmcError("MFMC: " + where + " points to an object without a TYPE attribute (expected a " + type +
                      " group)");
    return &it->second;
  }

  hid_t file_;
  std::map<haddr_t, TypedGroup> by_address_;         // object header address -> group (fixed after the walk)
  std::map<hobj_ref_t, const TypedGroup*> targets_;  // reference value -> its group in by_address_
};

int indexOf(const std::vector<std::string>& paths, const std::string& p) {
  const auto it = std::find(paths.begin(), paths.end(), p);
  return it == paths.end() ? -1 : static_cast<int>(it - paths.begin());
}

// Which (transmitter, receiver) matrix a sequence's A-scans form: decided from the laws, without reading samples.
MfmcFmcLayout fmcLayoutOf(const MfmcSequence& s) {
  MfmcFmcLayout out;
  const auto refuse = [&](const std::string& why) {
    out.matrix = FmcMatrix::kNone;
    out.reason = why;
    out.pairs.clear();
    return out;
  };
  int n = 0, probe = -2;
  out.pairs.resize(static_cast<std::size_t>(s.ascans));
  for (int a = 0; a < s.ascans; ++a) {
    for (const int law : {s.transmit_law[a], s.receive_law[a]}) {
      const MfmcLaw& l = s.laws.at(static_cast<std::size_t>(law));
      if (l.element.size() != 1)
        return refuse("law " + l.path + " of A-scan " + std::to_string(a) + " names " +
                      std::to_string(l.element.size()) + " elements (FMC laws name one)");
      const int p = l.probe.empty() ? -1 : l.probe[0];
      if (probe != -2 && p != probe) return refuse("its laws use more than one probe");
      probe = p;
      if (l.element[0] < 1) return refuse("law " + l.path + " names element " + std::to_string(l.element[0]));
    }
    const int tx = s.laws[static_cast<std::size_t>(s.transmit_law[a])].element[0] - 1;
    const int rx = s.laws[static_cast<std::size_t>(s.receive_law[a])].element[0] - 1;
    out.pairs[static_cast<std::size_t>(a)] = {tx, rx};
    n = std::max({n, tx + 1, rx + 1});
  }
  out.elements = n;
  const long long nn = static_cast<long long>(n) * n, half = static_cast<long long>(n) * (n + 1) / 2;
  std::vector<int> seen(static_cast<std::size_t>(nn), -1);
  if (s.ascans == nn) {
    for (int a = 0; a < s.ascans; ++a) {
      const auto [tx, rx] = out.pairs[static_cast<std::size_t>(a)];
      int& first = seen[static_cast<std::size_t>(tx) * n + rx];
      if (first >= 0)
        return refuse("A-scans " + std::to_string(first) + " and " + std::to_string(a) + " both hold transmitter " +
                      std::to_string(tx + 1) + ", receiver " + std::to_string(rx + 1));
      first = a;
    }
    out.matrix = FmcMatrix::kFull;
    return out;
  }
  if (s.ascans == half) {
    for (int a = 0; a < s.ascans; ++a) {
      const auto [tx, rx] = out.pairs[static_cast<std::size_t>(a)];
      int& first = seen[static_cast<std::size_t>(std::min(tx, rx)) * n + std::max(tx, rx)];
      if (first >= 0)
        return refuse("a half matrix, but A-scans " + std::to_string(first) + " and " + std::to_string(a) +
                      " both hold elements " + std::to_string(std::min(tx, rx) + 1) + " and " +
                      std::to_string(std::max(tx, rx) + 1));
      first = a;
    }
    out.matrix = FmcMatrix::kHalf;
    return out;
  }
  return refuse(std::to_string(s.ascans) + " A-scans for " + std::to_string(n) + " elements: neither a full (" +
                std::to_string(nn) + ") nor a half (" + std::to_string(half) + ") matrix");
}

}  // namespace

std::string MfmcFmcLayout::describe() const {
  const std::string n = std::to_string(elements);
  switch (matrix) {
    case FmcMatrix::kFull: return "full matrix (" + n + " x " + n + " A-scans)";
    case FmcMatrix::kHalf:
      return "half matrix (" + n + " x (" + n + " + 1) / 2 A-scans, completed by reciprocity h_ji = h_ij)";
    case FmcMatrix::kNone: break;
  }
  return "not FMC: " + reason;
}

MfmcReader::MfmcReader(const std::string& path) : file_(-1) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions, not stderr noise
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw MfmcError("MFMC: cannot open " + path);
  try {
    Handle root(H5Gopen2(file_, "/", H5P_DEFAULT), H5Gclose);
    // The root's TYPE is optional (MFMC 2.0.0b); when present it must say MFMC.
    const std::string root_type = stringAttribute(root.get(), "TYPE");
    if (!root_type.empty() && root_type != "MFMC")
      throw MfmcError("MFMC: " + path + ": the root's TYPE is '" + root_type + "', not MFMC");
    version_ = stringAttribute(root.get(), "VERSION");
    GroupIndex index(file_);
    const std::vector<std::string> probe_paths = index.ofType("PROBE");
    for (const std::string& probe_path : probe_paths) {
      Handle g(H5Gopen2(file_, probe_path.c_str(), H5P_DEFAULT), H5Gclose);
      MfmcProbe p;
      p.path = probe_path;
      p.centre_frequency = scalarAttributeOrDataset(g.get(), "CENTRE_FREQUENCY");
      p.element_position = triples(readDoubles(g.get(), "ELEMENT_POSITION", false, true));
      p.element_major = triples(readDoubles(g.get(), "ELEMENT_MAJOR", false, false));
      p.element_minor = triples(readDoubles(g.get(), "ELEMENT_MINOR", false, false));
      p.element_shape = readDoubles(g.get(), "ELEMENT_SHAPE", false, false);
      probes_.push_back(std::move(p));
    }
    const std::vector<std::string> sequence_paths = index.ofType("SEQUENCE");
    if (sequence_paths.empty() && probe_paths.empty() && root_type.empty())
      throw MfmcError("MFMC: " + path + " has no TYPE=MFMC and no PROBE or SEQUENCE group: not an MFMC file");
    for (const std::string& sequence_path : sequence_paths) {
      Handle g(H5Gopen2(file_, sequence_path.c_str(), H5P_DEFAULT), H5Gclose);
      MfmcSequence s;
      s.path = sequence_path;
      s.time_step = scalarAttributeOrDataset(g.get(), "TIME_STEP");
      s.start_time = scalarAttributeOrDataset(g.get(), "START_TIME");
      const std::vector<double> v = attributeOrDataset(g.get(), "SPECIMEN_VELOCITY", false);
      if (v.size() >= 2) {
        s.shear_velocity = v[0];
        s.longitudinal_velocity = v[1];
      }
      {
        if (H5Lexists(g.get(), "MFMC_DATA", H5P_DEFAULT) <= 0) throw MfmcError("MFMC: " + s.path + " has no MFMC_DATA");
        Handle ds(H5Dopen2(g.get(), "MFMC_DATA", H5P_DEFAULT), H5Dclose);
        const std::vector<hsize_t> d = dims(ds.get());
        if (d.size() != 3) throw MfmcError("MFMC: " + s.path + "/MFMC_DATA must have 3 dimensions");
        s.frames = static_cast<int>(d[0]);
        s.ascans = static_cast<int>(d[1]);
        s.samples = static_cast<int>(d[2]);
      }
      // The laws are the LAW groups the A-scans reference, wherever they sit (inside the sequence, in a group of
      // their own, ...), each read once.
      const std::vector<std::string> tx_paths = index.references(g.get(), s.path, "TRANSMIT_LAW", "LAW");
      const std::vector<std::string> rx_paths = index.references(g.get(), s.path, "RECEIVE_LAW", "LAW");
      if (static_cast<int>(tx_paths.size()) != s.ascans || static_cast<int>(rx_paths.size()) != s.ascans)
        throw MfmcError("MFMC: " + s.path + ": TRANSMIT_LAW/RECEIVE_LAW must have one entry per A-scan (" +
                        std::to_string(tx_paths.size()) + " and " + std::to_string(rx_paths.size()) + " for " +
                        std::to_string(s.ascans) + " A-scans)");
      std::vector<std::string> law_paths(tx_paths);
      law_paths.insert(law_paths.end(), rx_paths.begin(), rx_paths.end());
      std::sort(law_paths.begin(), law_paths.end());
      law_paths.erase(std::unique(law_paths.begin(), law_paths.end()), law_paths.end());
      std::map<std::string, int> law_index;
      for (const std::string& law_path : law_paths) {
        Handle lg(H5Gopen2(file_, law_path.c_str(), H5P_DEFAULT), H5Gclose);
        MfmcLaw law;
        law.path = law_path;
        for (double e : readDoubles(lg.get(), "ELEMENT", false, true)) {
          if (!std::isfinite(e) || e != std::round(e) || std::fabs(e) > 1e9)
            throw MfmcError("MFMC: " + law_path + "/ELEMENT holds " + std::to_string(e) + ", not an element index");
          law.element.push_back(static_cast<int>(e));
        }
        for (const std::string& pp : index.references(lg.get(), law_path, "PROBE", "PROBE"))
          law.probe.push_back(indexOf(probe_paths, pp));
        if (law.probe.size() == 1 && law.element.size() > 1) law.probe.assign(law.element.size(), law.probe[0]);
        if (law.probe.size() != law.element.size())
          throw MfmcError("MFMC: " + law_path + ": " + std::to_string(law.element.size()) + " ELEMENT entries but " +
                          std::to_string(law.probe.size()) + " PROBE references");
        law.delay = readDoubles(lg.get(), "DELAY", false, false);
        law.weight = readDoubles(lg.get(), "WEIGHTING", false, false);
        law_index[law_path] = static_cast<int>(s.laws.size());
        s.laws.push_back(std::move(law));
      }
      s.transmit_law.reserve(tx_paths.size());
      s.receive_law.reserve(rx_paths.size());
      for (const std::string& p : tx_paths) s.transmit_law.push_back(law_index.at(p));
      for (const std::string& p : rx_paths) s.receive_law.push_back(law_index.at(p));
      for (const std::string& p : index.references(g.get(), s.path, "PROBE_LIST", "PROBE"))
        s.probe_list.push_back(indexOf(probe_paths, p));
      const std::vector<Vec3> pos = triples(readDoubles(g.get(), "PROBE_POSITION", false, false));
      const std::vector<Vec3> xd = triples(readDoubles(g.get(), "PROBE_X_DIRECTION", false, false));
      const std::vector<Vec3> yd = triples(readDoubles(g.get(), "PROBE_Y_DIRECTION", false, false));
      const std::size_t np = std::max<std::size_t>(1, s.probe_list.size());
      for (std::size_t k = 0; k + np <= pos.size(); k += np) {
        std::vector<ProbePose> placement(np);
        for (std::size_t j = 0; j < np; ++j) {
          placement[j].position = pos[k + j];
          if (k + j < xd.size()) placement[j].x_direction = xd[k + j];
          if (k + j < yd.size()) placement[j].y_direction = yd[k + j];
        }
        s.placements.push_back(placement);
      }
      for (double v : readDoubles(g.get(), "PROBE_PLACEMENT_INDEX", false, false))
        s.placement_index.push_back(static_cast<int>(std::lround(v)) - 1);
      s.fmc = fmcLayoutOf(s);
      sequences_.push_back(std::move(s));
    }
    const std::vector<std::string> tfm_groups = index.ofType("USER_TFM");
    if (!tfm_groups.empty()) {
      image_group_ = tfm_groups.front();
      Handle ds(H5Dopen2(file_, (image_group_ + "/IMAGE").c_str(), H5P_DEFAULT), H5Dclose);
      if (!ds.ok()) throw MfmcError("MFMC: " + image_group_ + " has no IMAGE");
      const std::vector<hsize_t> d = dims(ds.get());
      if (d.size() != 3) throw MfmcError("MFMC: " + image_group_ + "/IMAGE must have 3 dimensions");
      images_ = static_cast<int>(d[0]);
    }
  } catch (...) {
    H5Fclose(file_);
    throw;
  }
}

MfmcReader::~MfmcReader() {
  if (file_ >= 0) H5Fclose(file_);
}

std::vector<float> MfmcReader::readFrame(int sequence, int frame) const {
  if (sequence < 0 || sequence >= static_cast<int>(sequences_.size())) throw MfmcError("MFMC: no such sequence");
  const MfmcSequence& s = sequences_[sequence];
  if (frame < 0 || frame >= s.frames) throw MfmcError("MFMC: frame out of range");
  Handle ds(H5Dopen2(file_, (s.path + "/MFMC_DATA").c_str(), H5P_DEFAULT), H5Dclose);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const hsize_t start[3] = {static_cast<hsize_t>(frame), 0, 0};
  const hsize_t count[3] = {1, static_cast<hsize_t>(s.ascans), static_cast<hsize_t>(s.samples)};
  check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "selecting a frame");
  Handle mem(H5Screate_simple(3, count, nullptr), H5Sclose);
  std::vector<float> out(static_cast<std::size_t>(s.ascans) * s.samples);
  check(H5Dread(ds.get(), H5T_NATIVE_FLOAT, mem.get(), space.get(), H5P_DEFAULT, out.data()), "reading MFMC_DATA");
  return out;
}

const MfmcFmcLayout& MfmcReader::fmcLayout(int sequence) const {
  if (sequence < 0 || sequence >= static_cast<int>(sequences_.size())) throw MfmcError("MFMC: no such sequence");
  return sequences_[sequence].fmc;
}

FmcData MfmcReader::readFmc(int sequence, int frame, ProbePose* pose) const {
  const MfmcFmcLayout& layout = fmcLayout(sequence);
  const MfmcSequence& s = sequences_[sequence];
  if (layout.matrix == FmcMatrix::kNone) throw MfmcError("MFMC: " + s.path + " is not FMC: " + layout.reason);
  const std::vector<float> data = readFrame(sequence, frame);
  double scale = 1.0;
  {
    Handle g(H5Gopen2(file_, s.path.c_str(), H5P_DEFAULT), H5Gclose);
    if (H5Aexists(g.get(), "USER_INT16_SCALE") > 0) scale = scalar(g.get(), "USER_INT16_SCALE", true);
  }
  const int n = layout.elements;
  FmcData fmc(n, n, s.samples, 1.0 / s.time_step, s.start_time, SampleFormat::kFloat32);
  for (int a = 0; a < s.ascans; ++a) {
    const auto [tx, rx] = layout.pairs[static_cast<std::size_t>(a)];
    const float* src = &data[static_cast<std::size_t>(a) * s.samples];
    float* dst = fmc.floatData() + fmc.index(tx, rx, 0);
    for (int t = 0; t < s.samples; ++t) dst[t] = static_cast<float>(src[t] * scale);
    // Half matrix: the unrecorded (rx, tx) A-scan equals the recorded one (reciprocity).
    if (layout.matrix == FmcMatrix::kHalf && tx != rx)
      std::copy(dst, dst + s.samples, fmc.floatData() + fmc.index(rx, tx, 0));
  }
  if (pose) {
    int placement = frame;
    if (!s.placement_index.empty()) placement = s.placement_index[static_cast<std::size_t>(frame) * s.ascans];
    if (placement >= 0 && placement < static_cast<int>(s.placements.size())) *pose = s.placements[placement][0];
  }
  return fmc;
}

TfmImage MfmcReader::readImage(int index, MfmcImageRecord* record) const {
  if (index < 0 || index >= images_) throw MfmcError("MFMC: image index out of range");
  Handle g(H5Gopen2(file_, image_group_.c_str(), H5P_DEFAULT), H5Gclose);
  TfmImage image;
  image.grid.nx = static_cast<int>(std::lround(scalar(g.get(), "NX", true)));
  image.grid.nz = static_cast<int>(std::lround(scalar(g.get(), "NZ", true)));
  const double x0 = scalar(g.get(), "X0", true), z0 = scalar(g.get(), "Z0", true);
  image.grid.x_min = x0;
  image.grid.z_min = z0;
  image.grid.x_max = x0 + (image.grid.nx - 1) * scalar(g.get(), "DX", true);
  image.grid.z_max = z0 + (image.grid.nz - 1) * scalar(g.get(), "DZ", true);
  Handle ds(H5Dopen2(g.get(), "IMAGE", H5P_DEFAULT), H5Dclose);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const hsize_t start[3] = {static_cast<hsize_t>(index), 0, 0};
  const hsize_t count[3] = {1, static_cast<hsize_t>(image.grid.nz), static_cast<hsize_t>(image.grid.nx)};
  check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "selecting an image");
  Handle mem(H5Screate_simple(3, count, nullptr), H5Sclose);
  image.amplitude.resize(image.grid.pixels());
  check(H5Dread(ds.get(), H5T_NATIVE_FLOAT, mem.get(), space.get(), H5P_DEFAULT, image.amplitude.data()),
        "reading " + image_group_ + "/IMAGE");
  if (record) {
    const auto at = [&](const char* name) { return readDoubles(g.get(), name, false, true).at(index); };
    const auto vec = [&](const char* name) {
      const std::vector<double> v = readDoubles(g.get(), name, false, true);
      return Vec3{{v.at(3 * index), v.at(3 * index + 1), v.at(3 * index + 2)}};
    };
    record->frame = static_cast<int>(std::lround(at("FRAME")));
    record->scan_point = static_cast<std::uint32_t>(std::lround(at("SCAN_POINT")));
    record->stamp = at("STAMP");
    record->pose_valid = at("POSE_VALID") != 0.0;
    record->pose.position = vec("PROBE_POSITION");
    record->pose.x_direction = vec("PROBE_X_DIRECTION");
    record->pose.y_direction = vec("PROBE_Y_DIRECTION");
    record->coupled = at("COUPLED") != 0.0;
    record->front_wall_db = at("FRONT_WALL_DB");
  }
  return image;
}

// ---------------------------------------------------------------------------------------------------------

namespace {

void writeStringAttribute(hid_t obj, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* p = value.c_str();
  h5::writeAttribute(obj, name, type.get(), type.get(), {}, &p);
}

// (1,) and longer double attributes, as MFMC files carry them.
void writeDoubleAttribute(hid_t obj, const char* name, const std::vector<double>& v) {
  h5::writeAttribute(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {v.size()}, v.data());
}

// Extensible dataset with `frames` = 0 rows of shape `row`, chunked one row per chunk.
void createExtensible(hid_t obj, const char* name, hid_t type, const std::vector<hsize_t>& row, bool compress) {
  std::vector<hsize_t> d = {0}, maxd = {H5S_UNLIMITED}, chunk = {1};
  for (hsize_t r : row) {
    d.push_back(r);
    maxd.push_back(r);
    chunk.push_back(r);
  }
  Handle space(H5Screate_simple(static_cast<int>(d.size()), d.data(), maxd.data()), H5Sclose);
  Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data());
  if (compress) H5Pset_deflate(plist.get(), 1);
  Handle ds(H5Dcreate2(obj, name, type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw MfmcError(std::string("MFMC: cannot create ") + name);
}

void appendRow(hid_t obj, const char* name, hid_t mem_type, const void* data) {
  Handle ds(H5Dopen2(obj, name, H5P_DEFAULT), H5Dclose);
  std::vector<hsize_t> d = dims(ds.get());
  std::vector<hsize_t> start(d.size(), 0), count = d;
  start[0] = d[0];
  count[0] = 1;
  d[0] += 1;
  check(H5Dset_extent(ds.get(), d.data()), std::string("extending ") + name);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), name);
  Handle mem(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), H5Sclose);
  check(H5Dwrite(ds.get(), mem_type, mem.get(), space.get(), H5P_DEFAULT, data), std::string("writing ") + name);
}

}  // namespace

MfmcWriter::MfmcWriter(const std::string& path, const AcousticSetup& setup, double sampling_rate, double start_time,
                       int samples, SampleFormat format)
    : file_(-1),
      sequence_(-1),
      elements_(setup.probe.elements),
      samples_(samples),
      sampling_rate_(sampling_rate),
      start_time_(start_time),
      format_(format) {
  setup.validate();
  if (!(sampling_rate > 0) || samples < 1) throw MfmcError("MFMC: sampling rate and samples must be positive");
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw MfmcError("MFMC: cannot create " + path);
  try {
    Handle root(H5Gopen2(file_, "/", H5P_DEFAULT), H5Gclose);
    writeStringAttribute(root.get(), "TYPE", "MFMC");
    writeStringAttribute(root.get(), "VERSION", "2.0.0");
    const int n = elements_;
    {
      Handle probe(H5Gcreate2(file_, "PROBE<1>", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      writeStringAttribute(probe.get(), "TYPE", "PROBE");
      writeDoubleAttribute(probe.get(), "CENTRE_FREQUENCY", {setup.probe.centre_frequency});
      std::vector<double> pos, major, minor, shape(n, 1.0);  // 1: rectangular
      for (const Point2& e : setup.elementPositions()) {
        pos.insert(pos.end(), {e.x, 0.0, e.z});
        major.insert(major.end(), {0.0, 0.5 * setup.probe.elevation, 0.0});
        minor.insert(minor.end(), {0.5 * setup.probe.element_width * std::cos(setup.couplant.angle), 0.0,
                                   -0.5 * setup.probe.element_width * std::sin(setup.couplant.angle)});
      }
      const std::vector<hsize_t> d = {static_cast<hsize_t>(n), 3};
      writeDataset(probe.get(), "ELEMENT_POSITION", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d, pos.data());
      writeDataset(probe.get(), "ELEMENT_MAJOR", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d, major.data());
      writeDataset(probe.get(), "ELEMENT_MINOR", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, d, minor.data());
      writeDataset(probe.get(), "ELEMENT_SHAPE", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(n)},
                   shape.data());
    }
    sequence_ = H5Gcreate2(file_, "SEQUENCE<1>", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (sequence_ < 0) throw MfmcError("MFMC: cannot create the sequence");
    writeStringAttribute(sequence_, "TYPE", "SEQUENCE");
    writeDoubleAttribute(sequence_, "TIME_STEP", {1.0 / sampling_rate});
    writeDoubleAttribute(sequence_, "START_TIME", {start_time});
    writeDoubleAttribute(sequence_, "SPECIMEN_VELOCITY", {setup.specimen.c_s, setup.specimen.c_l});
    hobj_ref_t probe_ref;
    check(H5Rcreate(&probe_ref, file_, "/PROBE<1>", H5R_OBJECT, -1), "referencing the probe");
    std::vector<hobj_ref_t> law_refs(n);
    for (int e = 0; e < n; ++e) {
      const std::string name = "LAW<" + std::to_string(e + 1) + ">";
      Handle law(H5Gcreate2(sequence_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
      writeStringAttribute(law.get(), "TYPE", "LAW");
      const int32_t element = e + 1;
      writeDataset(law.get(), "ELEMENT", H5T_STD_I32LE, H5T_NATIVE_INT32, {1}, &element);
      writeDataset(law.get(), "PROBE", H5T_STD_REF_OBJ, H5T_STD_REF_OBJ, {1}, &probe_ref);
      check(H5Rcreate(&law_refs[e], sequence_, name.c_str(), H5R_OBJECT, -1), "referencing a law");
    }
    std::vector<hobj_ref_t> tx(static_cast<std::size_t>(n) * n), rx(tx.size());
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        tx[i * n + j] = law_refs[i];
        rx[i * n + j] = law_refs[j];
      }
    }
    const std::vector<hsize_t> na = {static_cast<hsize_t>(n) * n};
    writeDataset(sequence_, "TRANSMIT_LAW", H5T_STD_REF_OBJ, H5T_STD_REF_OBJ, na, tx.data());
    writeDataset(sequence_, "RECEIVE_LAW", H5T_STD_REF_OBJ, H5T_STD_REF_OBJ, na, rx.data());
    writeDataset(sequence_, "PROBE_LIST", H5T_STD_REF_OBJ, H5T_STD_REF_OBJ, {1}, &probe_ref);
    createExtensible(sequence_, "MFMC_DATA", format == SampleFormat::kInt16 ? H5T_STD_I16LE : H5T_IEEE_F32LE,
                     {static_cast<hsize_t>(n) * n, static_cast<hsize_t>(samples)}, true);
    createExtensible(sequence_, "PROBE_PLACEMENT_INDEX", H5T_IEEE_F64LE, {static_cast<hsize_t>(n) * n}, false);
    for (const char* name : {"PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION"})
      createExtensible(sequence_, name, H5T_IEEE_F64LE, {1, 3}, false);
  } catch (...) {
    close();
    throw;
  }
}

MfmcWriter::~MfmcWriter() { close(); }

void MfmcWriter::close() {
  if (sequence_ >= 0) H5Gclose(sequence_);
  sequence_ = -1;
  if (file_ >= 0) H5Fclose(file_);
  file_ = -1;
}

void MfmcWriter::append(const FmcData& fmc, const ProbePose& pose) {
  if (file_ < 0) throw MfmcError("MFMC: writer is closed");
  if (fmc.txCount() != elements_ || fmc.rxCount() != elements_ || fmc.sampleCount() != samples_ ||
      fmc.format() != format_ || std::fabs(fmc.samplingRate() - sampling_rate_) > 1e-9 * sampling_rate_ ||
      std::fabs(fmc.startTime() - start_time_) > 1e-15)
    throw MfmcError("MFMC: frame does not match the sequence (sizes, rate, start time or format)");
  if (format_ == SampleFormat::kInt16) {
    if (frames_ == 0) {
      int16_scale_ = fmc.int16Scale();
      writeDoubleAttribute(sequence_, "USER_INT16_SCALE", {int16_scale_});
    } else if (fmc.int16Scale() != int16_scale_) {
      throw MfmcError("MFMC: int16 scale changed between frames");
    }
    appendRow(sequence_, "MFMC_DATA", H5T_NATIVE_INT16, fmc.int16Data());
  } else {
    appendRow(sequence_, "MFMC_DATA", H5T_NATIVE_FLOAT, fmc.floatData());
  }
  std::vector<double> placement(static_cast<std::size_t>(elements_) * elements_, frames_ + 1.0);
  appendRow(sequence_, "PROBE_PLACEMENT_INDEX", H5T_NATIVE_DOUBLE, placement.data());
  appendRow(sequence_, "PROBE_POSITION", H5T_NATIVE_DOUBLE, pose.position.data());
  appendRow(sequence_, "PROBE_X_DIRECTION", H5T_NATIVE_DOUBLE, pose.x_direction.data());
  appendRow(sequence_, "PROBE_Y_DIRECTION", H5T_NATIVE_DOUBLE, pose.y_direction.data());
  H5Fflush(file_, H5F_SCOPE_LOCAL);
  ++frames_;
}

void MfmcWriter::appendImage(const TfmImage& image, const MfmcImageRecord& record, double velocity,
                             const std::string& path, const std::string& mode) {
  if (file_ < 0) throw MfmcError("MFMC: writer is closed");
  const ImagingGrid& g = image.grid;
  if (image.amplitude.size() != g.pixels()) throw MfmcError("MFMC: image size does not match its grid");
  const hsize_t nz = static_cast<hsize_t>(g.nz), nx = static_cast<hsize_t>(g.nx);
  if (images_ == 0) {
    Handle group(H5Gcreate2(file_, "USER_TFM", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.ok()) throw MfmcError("MFMC: cannot create USER_TFM");
    writeStringAttribute(group.get(), "TYPE", "USER_TFM");
    writeStringAttribute(group.get(), "PATH", path);
    writeStringAttribute(group.get(), "MODE", mode);
    writeDoubleAttribute(group.get(), "X0", {g.x_min});
    writeDoubleAttribute(group.get(), "Z0", {g.z_min});
    writeDoubleAttribute(group.get(), "DX", {g.dx()});
    writeDoubleAttribute(group.get(), "DZ", {g.dz()});
    writeDoubleAttribute(group.get(), "NX", {static_cast<double>(g.nx)});
    writeDoubleAttribute(group.get(), "NZ", {static_cast<double>(g.nz)});
    writeDoubleAttribute(group.get(), "VELOCITY", {velocity});
    createExtensible(group.get(), "IMAGE", H5T_IEEE_F32LE, {nz, nx}, true);
    for (const char* name : {"FRAME", "SCAN_POINT", "STAMP", "POSE_VALID", "COUPLED", "FRONT_WALL_DB"})
      createExtensible(group.get(), name, H5T_IEEE_F64LE, {}, false);
    for (const char* name : {"PROBE_POSITION", "PROBE_X_DIRECTION", "PROBE_Y_DIRECTION"})
      createExtensible(group.get(), name, H5T_IEEE_F64LE, {3}, false);
    image_grid_ = g;
    image_velocity_ = velocity;
  } else if (g.nx != image_grid_.nx || g.nz != image_grid_.nz || g.x_min != image_grid_.x_min ||
             g.x_max != image_grid_.x_max || g.z_min != image_grid_.z_min || g.z_max != image_grid_.z_max ||
             velocity != image_velocity_) {
    throw MfmcError("MFMC: image grid or velocity changed within the run");
  }
  Handle group(H5Gopen2(file_, "USER_TFM", H5P_DEFAULT), H5Gclose);
  appendRow(group.get(), "IMAGE", H5T_NATIVE_FLOAT, image.amplitude.data());
  const auto put = [&](const char* name, double v) { appendRow(group.get(), name, H5T_NATIVE_DOUBLE, &v); };
  put("FRAME", record.frame);
  put("SCAN_POINT", record.scan_point);
  put("STAMP", record.stamp);
  put("POSE_VALID", record.pose_valid ? 1.0 : 0.0);
  put("COUPLED", record.coupled ? 1.0 : 0.0);
  put("FRONT_WALL_DB", record.front_wall_db);
  const ProbePose zero{{{0, 0, 0}}, {{0, 0, 0}}, {{0, 0, 0}}};
  const ProbePose& pose = record.pose_valid ? record.pose : zero;
  appendRow(group.get(), "PROBE_POSITION", H5T_NATIVE_DOUBLE, pose.position.data());
  appendRow(group.get(), "PROBE_X_DIRECTION", H5T_NATIVE_DOUBLE, pose.x_direction.data());
  appendRow(group.get(), "PROBE_Y_DIRECTION", H5T_NATIVE_DOUBLE, pose.y_direction.data());
  H5Fflush(file_, H5F_SCOPE_LOCAL);
  ++images_;
}

}  // namespace snake_ut
