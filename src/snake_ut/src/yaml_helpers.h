// Internal helpers for reading typed values from YAML maps with errors that name the dotted key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <utility>

#include "snake_ut/errors.h"

namespace snake_ut {
namespace detail {

inline std::string joinKey(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// Rejects keys that are not in `allowed`, so that a misspelt key fails loudly instead of being ignored.
inline void checkKeys(const YAML::Node& node, const std::string& prefix, std::initializer_list<const char*> allowed) {
  if (!node) return;
  if (!node.IsMap()) throw ConfigError(prefix, "expected a map");
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) throw ConfigError(joinKey(prefix, k), "unknown key");
  }
}

template <typename T>
void read(const YAML::Node& node, const std::string& prefix, const char* key, T* value) {
  if (!node || !node[key]) return;
  try {
    *value = node[key].as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(joinKey(prefix, key), "wrong type");
  }
}

// Reads a string key that must name one of `choices`; absent: `fallback`; else ConfigError "must be a or b, not 'x'".
template <typename T>
T readChoice(const YAML::Node& node, const std::string& prefix, const char* key, T fallback,
             std::initializer_list<std::pair<const char*, T>> choices) {
  std::string value;
  if (!node || !node[key]) return fallback;
  read(node, prefix, key, &value);
  std::string names;
  std::size_t k = 0;
  for (const auto& c : choices) {
    if (value == c.first) return c.second;
    if (k > 0) names += k + 1 == choices.size() ? " or " : ", ";
    names += c.first;
    ++k;
  }
  throw ConfigError(joinKey(prefix, key), "must be " + names + ", not '" + value + "'");
}

// Reads an angle given in degrees (key ends in _deg) into radians.
inline void readDeg(const YAML::Node& node, const std::string& prefix, const char* key, double* radians) {
  if (!node || !node[key]) return;
  double deg = 0.0;
  read(node, prefix, key, &deg);
  *radians = deg * 3.14159265358979323846 / 180.0;
}

inline void require(bool ok, const std::string& key, const std::string& reason) {
  if (!ok) throw ConfigError(key, reason);
}

inline YAML::Node loadFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, std::string("cannot read YAML: ") + e.what());
  }
}

}  // namespace detail
}  // namespace snake_ut
