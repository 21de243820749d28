/**
 * @file world_model.h
 * @brief The perceived world of the motion planner: an OctoMap occupancy tree filled from point clouds by ray
 *        insertion, with the arm's own links filtered out of every cloud (issue 13, item 3).
 *
 * Everything is in one "world" frame chosen by the caller (the node transforms clouds into it through tf; the planner
 * is given the arm mount pose in the same frame).  Unknown space counts as free: only what was seen is an obstacle.
 * The octomap headers stay in world_model.cpp; tree() hands out a snapshot for the collision checker.
 */
#ifndef SNAKE_MOTION_PLANNING_WORLD_MODEL_H
#define SNAKE_MOTION_PLANNING_WORLD_MODEL_H

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace octomap {
class OcTree;
}  // namespace octomap

namespace snake_motion_planning {

/// @brief A link of the arm as a cylinder of radius @p radius around the segment start -> end (world frame).
struct LinkSegment {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< one end of the axis, m
  Eigen::Vector3d end = Eigen::Vector3d::Zero();    ///< the other end, m
  double radius = 0.0;                              ///< m
};

/// @brief Distance from @p p to the axis segment of @p link (the cylinder's surface is at link.radius).
double distanceToAxis(const LinkSegment& link, const Eigen::Vector3d& p);

/// @brief Thrown for a file that cannot be written or read, or for invalid options (what() names the field).
class WorldModelError : public std::runtime_error {
 public:
  /// @param what description
  explicit WorldModelError(const std::string& what) : std::runtime_error("world model: " + what) {}
};

/// @brief Parameters of the occupancy tree (OctoMap's sensor model) and of the self filter.
struct WorldModelOptions {
  double resolution = 0.01;          ///< m, leaf size
  double max_range = 2.5;            ///< m, rays longer than this are cut (their end not marked); <= 0: unlimited
  double hit_probability = 0.7;      ///< probability update for an endpoint, (0.5, 1)
  double miss_probability = 0.4;     ///< probability update for a cell a ray passes, (0, 0.5)
  double occupancy_threshold = 0.5;  ///< a cell above it is occupied, (0, 1)
  double clamping_min = 0.12;        ///< lower clamping of the log-odds, (0, occupancy_threshold)
  double clamping_max = 0.97;        ///< upper clamping, (occupancy_threshold, 1)
  double self_filter_margin = 0.03;  ///< m added to each link radius when filtering the arm's own points, >= 0

  /// @brief Throws WorldModelError naming the first invalid field.
  void validate() const;
};

/// @brief What one insertion did.
struct InsertStats {
  std::size_t points_in = 0;          ///< points given
  std::size_t points_non_finite = 0;  ///< dropped: NaN / inf coordinates
  std::size_t points_self = 0;        ///< dropped: inside a link cylinder (+ margin)
  std::size_t points_inserted = 0;    ///< rays inserted
};

/**
 * @brief The occupancy tree.  Not thread-safe: one owner (the node) inserts and plans in turn; tree() returns a
 *        copy for a planner that runs beside new insertions.
 */
class WorldModel {
 public:
  /// @param options validated here  @throws WorldModelError for an invalid option
  explicit WorldModel(const WorldModelOptions& options = WorldModelOptions());
  ~WorldModel();
  WorldModel(const WorldModel&) = delete;
  WorldModel& operator=(const WorldModel&) = delete;

  /**
   * @brief Removes points inside the given link cylinders (radius + self_filter_margin) and non-finite points.
   * @param points world frame  @param links the arm's links (armLinkSegments())  @param[out] stats if not null
   */
  std::vector<Eigen::Vector3d> filterSelf(const std::vector<Eigen::Vector3d>& points,
                                          const std::vector<LinkSegment>& links, InsertStats* stats = nullptr) const;

  /**
   * @brief Ray insertion of a point cloud seen from @p origin: the cells along every ray become more free, its end
   *        cell more occupied.  The arm's own points are filtered out first (filterSelf()).
   * @param points world frame  @param origin sensor origin, world frame  @param links the arm's links (may be empty)
   * @throws WorldModelError for a non-finite origin
   */
  InsertStats insertPointCloud(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
                               const std::vector<LinkSegment>& links = {});

  /// @brief Forgets everything.
  void clear();
  /// @brief Writes the tree as an OctoMap binary file (.bt).  @throws WorldModelError when it cannot be written
  void save(const std::string& path) const;
  /// @brief Replaces the tree by an OctoMap binary file (.bt) of the same resolution.
  /// @throws WorldModelError when it cannot be read or has another resolution
  void load(const std::string& path);

  /// @brief Centres of the occupied cells of leaf size (for rviz markers / a PointCloud2), world frame; a pruned
  ///        leaf is listed as its cells.
  std::vector<Eigen::Vector3d> occupiedCellCentres() const;
  /// @brief Number of occupied cells of leaf size (occupiedCellCentres().size()).
  std::size_t occupiedCount() const;
  /// @brief True if the leaf holding @p p is known and occupied.
  bool isOccupied(const Eigen::Vector3d& p) const;
  /// @brief Leaf size, m.
  double resolution() const { return options_.resolution; }
  /// @brief The options in use.
  const WorldModelOptions& options() const { return options_; }
  /// @brief Increases on every change (insert, clear, load): a planner can tell that its snapshot is stale.
  std::uint64_t revision() const { return revision_; }
  /// @brief A copy of the tree for the collision checker (never null).
  std::shared_ptr<const octomap::OcTree> snapshot() const;

 private:
  WorldModelOptions options_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::uint64_t revision_ = 0;
  void configure();
};

}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_WORLD_MODEL_H
