// Private helper: typed access to a YAML map that names the full key path in every ConfigError.
#ifndef SNAKE_WORLD_YAML_READER_H
#define SNAKE_WORLD_YAML_READER_H

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <yaml-cpp/yaml.h>

#include "snake_kinematics/arm_model.h"
#include "snake_world/errors.h"

namespace snake_world {
namespace yaml_reader {

class Reader {
 public:
  Reader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (!node_.IsMap()) throw ConfigError(path_.empty() ? "<document>" : path_, "must be a map");
  }

  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  [[noreturn]] void fail(const std::string& k, const std::string& reason) const { throw ConfigError(key(k), reason); }
  bool has(const std::string& k) const { return static_cast<bool>(node_[k]); }

  YAML::Node get(const std::string& k) const {
    const YAML::Node v = node_[k];
    if (!v) fail(k, "missing");
    return v;
  }
  Reader child(const std::string& k) const {
    const YAML::Node v = get(k);
    if (!v.IsMap()) fail(k, "must be a map");
    return Reader(v, key(k));
  }
  std::vector<Reader> list(const std::string& k) const {
    const YAML::Node v = get(k);
    if (!v.IsSequence()) fail(k, "must be a list");
    std::vector<Reader> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string p = key(k) + "[" + std::to_string(i) + "]";
      if (!v[i].IsMap()) throw ConfigError(p, "must be a map");
      out.emplace_back(v[i], p);
    }
    return out;
  }

  std::string string(const std::string& k) const {
    const YAML::Node v = get(k);
    if (!v.IsScalar() || v.Scalar().empty()) fail(k, "must be a non-empty string");
    return v.Scalar();
  }
  bool boolean(const std::string& k) const {
    try {
      return get(k).as<bool>();
    } catch (const YAML::Exception&) {
      fail(k, "must be true or false");
    }
  }
  double number(const std::string& k) const { return toNumber(get(k), key(k)); }
  double positive(const std::string& k) const {
    const double v = number(k);
    if (!(v > 0.0)) fail(k, "must be > 0");
    return v;
  }
  double nonNegative(const std::string& k) const {
    const double v = number(k);
    if (v < 0.0) fail(k, "must be >= 0");
    return v;
  }

  Eigen::VectorXd vector(const std::string& k, int n) const {
    const YAML::Node v = get(k);
    if (!v.IsSequence() || static_cast<int>(v.size()) != n) {
      fail(k, "must be a list of " + std::to_string(n) + " numbers");
    }
    Eigen::VectorXd out(n);
    for (int i = 0; i < n; ++i) out[i] = toNumber(v[i], key(k) + "[" + std::to_string(i) + "]");
    return out;
  }
  Eigen::Vector2d vector2(const std::string& k) const { return vector(k, 2); }
  Eigen::Vector3d vector3(const std::string& k) const { return vector(k, 3); }
  Eigen::Vector2d positiveVector2(const std::string& k) const {
    const Eigen::Vector2d v = vector2(k);
    if (!(v.minCoeff() > 0.0)) fail(k, "every entry must be > 0");
    return v;
  }
  Eigen::Vector3d positiveVector3(const std::string& k) const {
    const Eigen::Vector3d v = vector3(k);
    if (!(v.minCoeff() > 0.0)) fail(k, "every entry must be > 0");
    return v;
  }
  /// Any non-zero vector, normalised.
  Eigen::Vector3d unitVector3(const std::string& k) const {
    const Eigen::Vector3d v = vector3(k);
    if (!(v.norm() > 1e-12)) fail(k, "must be a non-zero direction");
    return v.normalized();
  }
  Eigen::Vector4d unitInterval4(const std::string& k) const {
    const Eigen::Vector4d v = vector(k, 4);
    if (v.minCoeff() < 0.0 || v.maxCoeff() > 1.0) fail(k, "every entry must lie in [0, 1]");
    return v;
  }
  /// {xyz: [...], rpy_deg: [...]} (rpy_deg optional), URDF fixed-axis rpy.
  Eigen::Isometry3d pose(const std::string& k) const {
    const Reader p = child(k);
    const Eigen::Vector3d xyz = p.vector3("xyz");
    const Eigen::Vector3d rpy = p.has("rpy_deg") ? Eigen::Vector3d(p.vector3("rpy_deg") * (M_PI / 180.0))
                                                 : Eigen::Vector3d::Zero();
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.translation() = xyz;
    out.linear() = snake_kinematics::rpyToRotation(rpy.x(), rpy.y(), rpy.z());
    return out;
  }

 private:
  static double toNumber(const YAML::Node& v, const std::string& where) {
    double out = 0.0;
    try {
      out = v.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(where, "not a number");
    }
    if (!std::isfinite(out)) throw ConfigError(where, "must be finite");
    return out;
  }

  YAML::Node node_;
  std::string path_;
};

}  // namespace yaml_reader
}  // namespace snake_world

#endif  // SNAKE_WORLD_YAML_READER_H
