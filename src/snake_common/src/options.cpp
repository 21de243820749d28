#include "snake_common/options.h"
#include <algorithm>

#include <cstdlib>
#include <limits>

namespace snake_common {

const char* toString(OptionsErrorKind kind) {
  switch (kind) {
    case OptionsErrorKind::kFile: return "unreadable file";
    case OptionsErrorKind::kMissing: return "missing key";
    case OptionsErrorKind::kWrongType: return "wrong type";
    case OptionsErrorKind::kOutOfRange: return "out of range";
    case OptionsErrorKind::kUnknownKey: return "unknown key";
    case OptionsErrorKind::kInvalid: return "invalid";
  }
  return "invalid";
}

namespace {
std::string compose(const std::string& file, const std::string& key_path, const std::string& reason) {
  std::string s;
  if (!file.empty()) s = file + ": ";
  if (!key_path.empty()) s += key_path + ": ";
  return s + reason;
}
}  // namespace

OptionsError::OptionsError(OptionsErrorKind kind, std::string file, std::string key_path, std::string reason)
    : std::runtime_error(compose(file, key_path, reason)),
      kind_(kind),
      file_(std::move(file)),
      key_path_(std::move(key_path)),
      reason_(std::move(reason)) {}

void require(bool ok, const std::string& key, const std::string& reason) {
  if (!ok) throw OptionsError(OptionsErrorKind::kOutOfRange, "", key, reason);
}

std::string expandHome(const std::string& path) {
  if (path.rfind("~/", 0) == 0) {
    const char* home = std::getenv("HOME");
    return std::string(home ? home : "") + path.substr(1);
  }
  return path;
}

OptionsReader::OptionsReader(std::shared_ptr<Document> doc, std::size_t map_index, std::string path)
    : doc_(std::move(doc)), index_(map_index), path_(std::move(path)) {}

namespace {
OptionsReader rootOf(const YAML::Node& root, const std::string& source, const std::string& root_key) {
  if (root_key.empty()) {
    if (!root.IsMap() && !root.IsNull())
      throw OptionsError(OptionsErrorKind::kWrongType, source, "", "the document must be a map");
    return OptionsReader::fromNode(root.IsNull() ? YAML::Node(YAML::NodeType::Map) : root, source, "");
  }
  if (!root.IsMap() || !root[root_key])
    throw OptionsError(OptionsErrorKind::kMissing, source, root_key, "missing (top-level map of the file)");
  return OptionsReader::fromNode(root[root_key], source, root_key);
}
}  // namespace

OptionsReader OptionsReader::fromFile(const std::string& path, const std::string& root_key) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw OptionsError(OptionsErrorKind::kFile, path, "", "cannot open the file");
  } catch (const YAML::Exception& e) {
    throw OptionsError(OptionsErrorKind::kFile, path, "", std::string("not valid YAML: ") + e.what());
  }
  return rootOf(root, path, root_key);
}

OptionsReader OptionsReader::fromString(const std::string& yaml_text, const std::string& source,
                                        const std::string& root_key) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw OptionsError(OptionsErrorKind::kFile, source, "", std::string("not valid YAML: ") + e.what());
  }
  return rootOf(root, source, root_key);
}

OptionsReader OptionsReader::fromNode(const YAML::Node& node, const std::string& source, const std::string& path) {
  if (!node.IsMap()) throw OptionsError(OptionsErrorKind::kWrongType, source, path, "must be a map");
  auto doc = std::make_shared<Document>();
  doc->file = source;
  doc->maps.push_back(Map{node, path, {}, {}});
  return OptionsReader(doc, 0, path);
}

namespace {
/** @brief Edit distance of two short keys (optimal string alignment: a swap of neighbours is one edit). */
std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}
}  // namespace

std::string OptionsReader::misspelling(const Map& m, const std::string& key) {
  // A key nobody has asked for, one edit from the missing one (two for long keys; a swap of neighbours is one):
  // most likely the same key, mistyped.
  if (!m.node.IsMap()) return "";
  for (const auto& item : m.node) {
    const std::string other = item.first.Scalar();
    if (other == key || m.read.count(other)) continue;
    if (editDistance(other, key) <= (key.size() >= 8 ? 2u : 1u))
      return " (the map has '" + other + "': a misspelling?)";
  }
  return "";
}

OptionsReader::Map& OptionsReader::self() const { return doc_->maps[index_]; }
const std::string& OptionsReader::file() const { return doc_->file; }

bool OptionsReader::has(const std::string& key) const {
  self().asked.insert(key);
  const YAML::Node n = self().node[key];
  return n && !n.IsNull();
}

YAML::Node OptionsReader::child(const std::string& key) const {
  Map& m = self();
  m.read.insert(key);
  const YAML::Node n = m.node[key];
  if (!n) throw OptionsError(OptionsErrorKind::kMissing, file(), keyPath(key), "missing key" + misspelling(m, key));
  if (n.IsNull()) throw OptionsError(OptionsErrorKind::kMissing, file(), keyPath(key), "has no value");
  return n;
}

void OptionsReader::fail(const std::string& key, const std::string& reason, OptionsErrorKind kind) const {
  throw OptionsError(kind, file(), keyPath(key), reason);
}

double OptionsReader::getFinite(const std::string& key) const {
  const double v = get<double>(key);
  if (!std::isfinite(v)) fail(key, "must be a finite number");
  return v;
}

double OptionsReader::getPositive(const std::string& key) const {
  const double v = getFinite(key);
  if (!(v > 0.0)) fail(key, "must be > 0");
  return v;
}

double OptionsReader::getNonNegative(const std::string& key) const {
  const double v = getFinite(key);
  if (!(v >= 0.0)) fail(key, "must be >= 0");
  return v;
}

std::string OptionsReader::getNonEmpty(const std::string& key) const {
  std::string v = get<std::string>(key);
  if (v.empty()) fail(key, "must not be empty");
  return v;
}

std::vector<double> OptionsReader::getFiniteList(const std::string& key, std::size_t size) const {
  std::vector<double> v = getList<double>(key, size);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]))
      throw OptionsError(OptionsErrorKind::kOutOfRange, file(), keyPath(key) + "[" + std::to_string(i) + "]",
                         "must be a finite number");
  }
  return v;
}

namespace {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}
}  // namespace

double OptionsReader::getInRange(const std::string& key, double lo, double hi) const {
  const double v = get<double>(key);
  if (!finiteIn(v, lo, hi)) fail(key, "must be in [" + number(lo) + ", " + number(hi) + "], not " + number(v));
  return v;
}

double OptionsReader::getInRange(const std::string& key, double lo, double hi, double fallback) const {
  if (!has(key)) {
    self().read.insert(key);
    return fallback;
  }
  return getInRange(key, lo, hi);
}

int OptionsReader::getInt(const std::string& key, int lo, int hi) const {
  const long long v = get<long long>(key);
  if (v < lo || v > hi)
    fail(key,
         "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not " + std::to_string(v));
  return static_cast<int>(v);
}

int OptionsReader::getInt(const std::string& key, int lo, int hi, int fallback) const {
  if (!has(key)) {
    self().read.insert(key);
    return fallback;
  }
  return getInt(key, lo, hi);
}

OptionsReader OptionsReader::map(const std::string& key) const {
  const YAML::Node n = child(key);
  if (!n.IsMap()) fail(key, "must be a map", OptionsErrorKind::kWrongType);
  doc_->maps.push_back(Map{n, keyPath(key), {}, {}});
  return OptionsReader(doc_, doc_->maps.size() - 1, keyPath(key));
}

bool OptionsReader::hasMap(const std::string& key) const {
  self().asked.insert(key);
  const YAML::Node n = self().node[key];
  return n && n.IsMap();
}

std::vector<OptionsReader> OptionsReader::mapList(const std::string& key) const {
  const YAML::Node n = child(key);
  if (!n.IsSequence()) fail(key, "must be a list of maps", OptionsErrorKind::kWrongType);
  std::vector<OptionsReader> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = keyPath(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw OptionsError(OptionsErrorKind::kWrongType, file(), p, "must be a map");
    doc_->maps.push_back(Map{n[i], p, {}, {}});
    out.push_back(OptionsReader(doc_, doc_->maps.size() - 1, p));
  }
  return out;
}

std::vector<std::string> OptionsReader::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : self().node) out.push_back(kv.first.as<std::string>());
  return out;
}

void OptionsReader::ignore(const std::string& key) const { self().read.insert(key); }

YAML::Node OptionsReader::raw(const std::string& key) const { return child(key); }

std::string OptionsReader::validKeys(const Map& m) {
  std::set<std::string> keys = m.read;
  keys.insert(m.asked.begin(), m.asked.end());
  if (keys.empty()) return " (this map takes no keys)";
  std::string s = m.path.empty() ? " (valid top-level keys: " : " (valid keys of " + m.path + ": ";
  for (auto k = keys.begin(); k != keys.end(); ++k) s += (k == keys.begin() ? "" : ", ") + *k;
  return s + ")";
}

void OptionsReader::finish() const {
  // Every map reached from this one was registered after it, under a path that starts with this one's.
  for (std::size_t i = index_; i < doc_->maps.size(); ++i) {
    const Map& m = doc_->maps[i];
    const bool below = path_.empty() || m.path == path_ ||
                       (m.path.size() > path_.size() && m.path.compare(0, path_.size(), path_) == 0 &&
                        (m.path[path_.size()] == '.' || m.path[path_.size()] == '['));
    if (i != index_ && !below) continue;
    for (const auto& kv : m.node) {
      const std::string key = kv.first.as<std::string>();
      if (!m.read.count(key)) {
        const std::string p = m.path.empty() ? key : m.path + "." + key;
        throw OptionsError(OptionsErrorKind::kUnknownKey, file(), p, "unknown key" + validKeys(m));
      }
    }
  }
}

}  // namespace snake_common
