/**
 * @file yaml_access.h
 * @brief Strict YAML access for the plants' option loaders: unknown keys, missing keys, wrong types and non-finite
 *        numbers become the loader's typed error (constructed as Error(key_path, reason)).
 */
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <string>

namespace snake_sim {
namespace plant {

template <class Error>
struct YamlAccess {
  /** @brief Every map is checked for unknown keys, so a typo fails instead of silently keeping a default. */
  static void requireOnly(const YAML::Node& node, const std::string& path, const std::set<std::string>& allowed) {
    if (!node.IsMap()) throw Error(path, "must be a map");
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) throw Error(path + "." + key, "unknown key");
    }
  }

  /** @brief The child @p key of @p node; missing is an error. */
  static YAML::Node child(const YAML::Node& node, const std::string& path, const std::string& key) {
    const YAML::Node c = node[key];
    if (!c) throw Error(path + "." + key, "missing");
    return c;
  }

  /** @brief The value of @p key as T; a wrong type is an error. */
  template <typename T>
  static T get(const YAML::Node& node, const std::string& path, const std::string& key) {
    const YAML::Node c = child(node, path, key);
    try {
      return c.as<T>();
    } catch (const YAML::Exception&) {
      throw Error(path + "." + key, "has the wrong type");
    }
  }

  /** @brief A finite number. */
  static double getFinite(const YAML::Node& node, const std::string& path, const std::string& key) {
    const double v = get<double>(node, path, key);
    if (!std::isfinite(v)) throw Error(path + "." + key, "must be finite");
    return v;
  }
};

}  // namespace plant
}  // namespace snake_sim
