/**
 * @file kdl_reference.h
 * @brief Test/bench helper: an independent KDL model of the arm built from urdf/snake.urdf with kdl_parser.
 *
 * Header-only; used by the tests and by bench_ik, never by the library (which links no KDL).
 */
#ifndef SNAKE_KINEMATICS_TEST_KDL_REFERENCE_H
#define SNAKE_KINEMATICS_TEST_KDL_REFERENCE_H

#include <stdexcept>
#include <string>

#include <urdf/model.h>
#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

namespace snake_kinematics {
namespace testing {

/// @brief A KDL chain between two URDF links with the URDF joint limits of its movable joints.
struct KdlReference {
  KDL::Chain chain;
  KDL::JntArray lower;
  KDL::JntArray upper;

  /**
   * @brief Builds the chain @p root -> @p tip from a URDF file.
   * @throws std::runtime_error when the file cannot be parsed or the chain does not exist
   */
  static KdlReference load(const std::string& urdf_path, const std::string& root, const std::string& tip) {
    urdf::Model model;
    if (!model.initFile(urdf_path)) throw std::runtime_error("cannot parse URDF " + urdf_path);
    KDL::Tree tree;
    if (!kdl_parser::treeFromUrdfModel(model, tree)) throw std::runtime_error("kdl_parser failed on " + urdf_path);
    KdlReference out;
    if (!tree.getChain(root, tip, out.chain)) throw std::runtime_error("no chain " + root + " -> " + tip);
    const unsigned n = out.chain.getNrOfJoints();
    out.lower.resize(n);
    out.upper.resize(n);
    unsigned j = 0;
    for (const KDL::Segment& segment : out.chain.segments) {
      if (segment.getJoint().getType() == KDL::Joint::None) continue;
      const urdf::JointConstSharedPtr joint = model.getJoint(segment.getJoint().getName());
      if (!joint || !joint->limits) throw std::runtime_error("joint without limits: " + segment.getJoint().getName());
      out.lower(j) = joint->limits->lower;
      out.upper(j) = joint->limits->upper;
      ++j;
    }
    return out;
  }
};

/// @brief KDL frame as an Eigen isometry.
inline Eigen::Isometry3d toEigen(const KDL::Frame& f) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out.linear()(r, c) = f.M(r, c);
    out.translation()[r] = f.p[r];
  }
  return out;
}

/// @brief Eigen isometry as a KDL frame.
inline KDL::Frame toKdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

}  // namespace testing
}  // namespace snake_kinematics

#endif  // SNAKE_KINEMATICS_TEST_KDL_REFERENCE_H
