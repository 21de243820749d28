/**
 * @file options.h
 * @brief The one strict YAML reader of the workspace: every node loads its options through OptionsReader.
 *
 * Rules, the same for every file:
 * - a key that is read must be there (get()), unless the caller gives a fallback (get(key, fallback));
 * - a value of the wrong type, an out-of-range value and a key nobody reads are errors;
 * - every error is one OptionsError naming the file and the dotted key path ("arm_driver.yaml: driver.feed.motor_id:
 *   must be in [1, 25]").
 *
 * Usage:
 * @code
 *   snake_common::OptionsReader root = snake_common::OptionsReader::fromFile(path, "driver");
 *   o.cycle_rate = root.getInRange("cycle_rate", 10.0, 500.0);
 *   snake_common::OptionsReader feed = root.map("feed");
 *   o.feed_id = feed.getInRange("motor_id", 1, 25);
 *   root.finish();   // refuses keys nobody read, in every map reached from root
 * @endcode
 */
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <deque>
#include <initializer_list>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace snake_common {

/** @brief What is wrong with an option. */
enum class OptionsErrorKind {
  kFile,        ///< the file cannot be read or is not YAML
  kMissing,     ///< a required key is absent
  kWrongType,   ///< the value does not convert to the type asked for
  kOutOfRange,  ///< the value is outside its range or not finite
  kUnknownKey,  ///< a key that no reader takes (usually a misspelling)
  kInvalid,     ///< any other inconsistency (e.g. two ids that repeat)
};

/** @brief Name of a kind ("missing key", "wrong type", ...). */
const char* toString(OptionsErrorKind kind);

/**
 * @brief One bad option. what() is "<file>: <key path>: <reason>" (parts that are empty are left out).
 */
class OptionsError : public std::runtime_error {
 public:
  /**
   * @param kind what is wrong
   * @param file the file (or the name given to a string source); may be empty while validating a struct
   * @param key_path dotted path of the key, e.g. "driver.feed.motor_id"; list items as "ids[3]"
   * @param reason what is wrong with it, in words
   */
  OptionsError(OptionsErrorKind kind, std::string file, std::string key_path, std::string reason);

  OptionsErrorKind kind() const { return kind_; }
  const std::string& file() const { return file_; }
  const std::string& keyPath() const { return key_path_; }
  const std::string& reason() const { return reason_; }
  /** @brief The same error with @p file set (for validate() errors rethrown by a loader). */
  OptionsError withFile(const std::string& file) const { return OptionsError(kind_, file, key_path_, reason_); }

 private:
  OptionsErrorKind kind_;
  std::string file_;
  std::string key_path_;
  std::string reason_;
};

/**
 * @brief Throws OptionsError(kOutOfRange, "", key, reason) unless @p ok: for the validate() of an options struct.
 */
void require(bool ok, const std::string& key, const std::string& reason);

/**
 * @brief Runs @p validate (an options struct's validate(), whose errors name no file) for what @p reader loaded:
 *        an OptionsError without a file gets the reader's file, any other error passes unchanged.
 */
template <typename Reader, typename F>
void validateIn(const Reader& reader, F&& validate) {
  try {
    validate();
  } catch (const OptionsError& e) {
    if (!e.file().empty()) throw;
    throw e.withFile(reader.file());
  }
}

/** @brief True for a finite @p v in [lo, hi]. */
inline bool finiteIn(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

/** @brief Replaces a leading "~/" by $HOME. */
std::string expandHome(const std::string& path);

/**
 * @brief Strict view of one YAML map. Copies share the bookkeeping of the document they come from.
 */
class OptionsReader {
 public:
  /**
   * @brief Loads @p path; with @p root_key the view is that top-level map and other top-level keys are left to
   *        other readers of the same file (several nodes share config/arm.yaml); without it the whole document.
   * @throws OptionsError (kFile, kMissing)
   */
  static OptionsReader fromFile(const std::string& path, const std::string& root_key = "");
  /** @brief As fromFile() for YAML text; @p source names it in errors. */
  static OptionsReader fromString(const std::string& yaml_text, const std::string& source,
                                  const std::string& root_key = "");
  /**
   * @brief A view of an already parsed node (e.g. a section a caller holds).
   * @param path dotted path of @p node inside @p source
   */
  static OptionsReader fromNode(const YAML::Node& node, const std::string& source, const std::string& path);

  /** @brief True if @p key is present (does not mark it as read; finish() lists it among the valid keys). */
  bool has(const std::string& key) const;
  /** @brief Required value. @throws OptionsError kMissing / kWrongType */
  template <class T>
  T get(const std::string& key) const;
  /** @brief Optional value: @p fallback where the key is absent. @throws OptionsError kWrongType */
  template <class T>
  T get(const std::string& key, const T& fallback) const;
  /** @brief Required finite number in [lo, hi]. */
  double getInRange(const std::string& key, double lo, double hi) const;
  /** @brief Optional finite number in [lo, hi]. */
  double getInRange(const std::string& key, double lo, double hi, double fallback) const;
  /** @brief Required integer in [lo, hi]. */
  int getInt(const std::string& key, int lo, int hi) const;
  /** @brief Optional integer in [lo, hi]. */
  int getInt(const std::string& key, int lo, int hi, int fallback) const;
  /** @brief Required finite number. */
  double getFinite(const std::string& key) const;
  /** @brief Required finite number > 0 (a length, a mass, a rate). @throws OptionsError kOutOfRange "must be > 0" */
  double getPositive(const std::string& key) const;
  /** @brief Required finite number >= 0. @throws OptionsError kOutOfRange "must be >= 0" */
  double getNonNegative(const std::string& key) const;
  /** @brief Required string that is not empty (a name, a frame). @throws OptionsError kOutOfRange when empty */
  std::string getNonEmpty(const std::string& key) const;
  /** @brief Required list; @p size 0 = any length. Each item converted to T (errors name "key[i]"). */
  template <class T>
  std::vector<T> getList(const std::string& key, std::size_t size = 0) const;
  /** @brief Required list of finite numbers; @p size 0 = any length. @throws OptionsError naming "key[i]" */
  std::vector<double> getFiniteList(const std::string& key, std::size_t size = 0) const;
  /**
   * @brief Required string that must be one of @p choices; returns its value.
   * @throws OptionsError kOutOfRange "must be a, b or c, not 'x'"
   */
  template <class T>
  T getChoice(const std::string& key, std::initializer_list<std::pair<const char*, T>> choices) const;
  /** @brief As getChoice() with @p fallback where the key is absent. */
  template <class T>
  T getChoice(const std::string& key, std::initializer_list<std::pair<const char*, T>> choices,
              const T& fallback) const;

  /** @brief The required child map @p key. */
  OptionsReader map(const std::string& key) const;
  /** @brief True if @p key is present and is a map. */
  bool hasMap(const std::string& key) const;
  /** @brief The items of the required list of maps @p key. */
  std::vector<OptionsReader> mapList(const std::string& key) const;
  /** @brief The keys of this map, in file order (for maps keyed by name). */
  std::vector<std::string> keys() const;
  /** @brief Marks @p key as read without reading it (a key another program takes). */
  void ignore(const std::string& key) const;
  /** @brief The raw node of @p key (marked as read); for values the reader has no accessor for. */
  YAML::Node raw(const std::string& key) const;

  /**
   * @brief Refuses keys nobody read, in this map and in every map reached from it through map() / mapList().
   * @throws OptionsError kUnknownKey naming the first such key, its reason listing the keys that map accepts
   *         (those read, defaulted, ignored or probed with has() / hasMap()):
   *         "unknown key (valid keys of tfm: band_pass, grid, ...)"
   */
  void finish() const;

  /** @brief Throws OptionsError(@p kind) for @p key of this map (for checks that involve several keys). */
  [[noreturn]] void fail(const std::string& key, const std::string& reason,
                         OptionsErrorKind kind = OptionsErrorKind::kOutOfRange) const;

  /** @brief The file (or source name) this view belongs to. */
  const std::string& file() const;
  /** @brief Dotted path of this map ("" for the document root). */
  const std::string& path() const { return path_; }
  /** @brief Dotted path of @p key in this map. */
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

 private:
  struct Document;
  struct Map {
    YAML::Node node;
    std::string path;
    std::set<std::string> read;
    std::set<std::string> asked;  // keys probed with has() / hasMap(): valid keys of the map, not read by that
  };
  OptionsReader(std::shared_ptr<Document> doc, std::size_t map_index, std::string path);
  YAML::Node child(const std::string& key) const;  // marks read; throws kMissing
  template <class T>
  T convert(const YAML::Node& n, const std::string& key_path) const;
  Map& self() const;
  /// " (the map has 'prot': a misspelling?)" for a missing @p key, or empty.
  static std::string misspelling(const Map& m, const std::string& key);
  /// " (valid keys of PATH: a, b)": the keys the map's loader read, defaulted, ignored or probed, sorted.
  static std::string validKeys(const Map& m);

  std::shared_ptr<Document> doc_;
  std::size_t index_ = 0;
  std::string path_;
};

// ---- templates ---------------------------------------------------------------------------------------------

struct OptionsReader::Document {
  std::string file;
  std::deque<Map> maps;  // deque: references stay valid as maps are added
};

template <class T>
T OptionsReader::convert(const YAML::Node& n, const std::string& key_path) const {
  if (!n.IsScalar() && !(n.IsSequence() || n.IsMap())) fail(key_path, "has no value", OptionsErrorKind::kWrongType);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    std::string got = n.IsScalar() ? "'" + n.Scalar() + "'" : (n.IsSequence() ? "a list" : "a map");
    throw OptionsError(OptionsErrorKind::kWrongType, file(), key_path, "has the wrong type (" + got + ")");
  }
}

template <class T>
T OptionsReader::get(const std::string& key) const {
  return convert<T>(child(key), keyPath(key));
}

template <class T>
T OptionsReader::get(const std::string& key, const T& fallback) const {
  if (!has(key)) {
    self().read.insert(key);
    return fallback;
  }
  return get<T>(key);
}

template <class T>
std::vector<T> OptionsReader::getList(const std::string& key, std::size_t size) const {
  const YAML::Node n = child(key);
  if (!n.IsSequence()) fail(key, "must be a list", OptionsErrorKind::kWrongType);
  if (size != 0 && n.size() != size)
    fail(key, "must list exactly " + std::to_string(size) + " items, not " + std::to_string(n.size()));
  std::vector<T> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i)
    out.push_back(convert<T>(n[i], keyPath(key) + "[" + std::to_string(i) + "]"));
  return out;
}

template <class T>
T OptionsReader::getChoice(const std::string& key, std::initializer_list<std::pair<const char*, T>> choices) const {
  const std::string value = get<std::string>(key);
  std::string names;
  std::size_t k = 0;
  for (const auto& c : choices) {
    if (value == c.first) return c.second;
    if (k > 0) names += k + 1 == choices.size() ? " or " : ", ";
    names += c.first;
    ++k;
  }
  fail(key, "must be " + names + ", not '" + value + "'");
}

template <class T>
T OptionsReader::getChoice(const std::string& key, std::initializer_list<std::pair<const char*, T>> choices,
                           const T& fallback) const {
  if (!has(key)) {
    self().read.insert(key);
    return fallback;
  }
  return getChoice<T>(key, choices);
}

}  // namespace snake_common
