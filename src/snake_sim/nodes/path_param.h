/**
 * @file path_param.h
 * @brief The simulator nodes' file parameters: every data file comes from a private parameter (the launch files
 *        give the package's config/ files); a node carries no built-in path, so it runs the same from the source
 *        tree and from an install space.
 */
#pragma once

#include <ros/ros.h>

#include <stdexcept>
#include <string>

namespace snake_sim {

/**
 * @brief Reads the private string parameter @p name, the path of a file the node needs.
 * @param pnh the node's private handle
 * @param name parameter name without the `~`
 * @param example the shipped file it usually names, for the message (e.g. "config/arm.yaml")
 * @return the path, never empty
 * @throws std::invalid_argument naming the parameter when it is missing, not a string or empty
 */
inline std::string requiredPathParam(const ros::NodeHandle& pnh, const std::string& name, const std::string& example) {
  std::string path;
  if (!pnh.getParam(name, path) || path.empty())
    throw std::invalid_argument("~" + name + " missing: the path of a YAML file such as " + example +
                                " (the launch files set it)");
  return path;
}

}  // namespace snake_sim
