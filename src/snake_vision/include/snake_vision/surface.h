/**
 * @file surface.h
 * @brief B-spline surface of the part (own code: SISL is AGPL): a tensor-product cubic height field over a fitted
 *        base plane or cylinder, least squares with a smoothing term; point, normal and principal curvatures.
 *
 * The surface is S(u, v) = B(u, v, h(u, v)) with h = sum_ij N_i(u) N_j(v) c_ij (cubic B-splines on clamped
 * uniform knots, snake_kinematics' basis) and B the base:
 *  - plane: B = o + u e1 + v e2 + h n (u, v, h in metres);
 *  - cylinder: B = c + v a + (r + h) (cos t e1 + sin t e2), t = u / r (u is arc length at the base radius r,
 *    v is along the axis a, h is radial).
 * So (u, v) are metres on the part, and raster lines in (u, v) are (to first order in h) lines on the surface.
 * The outward normal points away from the material: towards the side the points were seen from (plane) or away
 * from the axis (cylinder, the outer wall of a pipe). Curvatures are positive where the surface is convex towards
 * the outward normal (the outer wall of a pipe of radius R has k1 = 1 / R, k2 = 0).
 *
 * Creases: when the heights show a weld cap (a long straight bead, raised or sunken, whose cross-section is fitted
 * by a circular arc meeting the base at more than crease_angle_deg), its two toe lines (where the data reach the
 * base, within the arc's toes: a flat-topped cap's arc meets the base beyond its sides) get triple knots, so the
 * surface is C0 there and the bending term is left out across them: the kink stays at the toe instead of tilting
 * the base metal beside it over a knot span. On a plane the (u, v) axes are turned so that v runs along the bead;
 * on a cylinder the bead must run along u or v (a seam or a girth weld).
 */
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

#include "snake_common/options.h"

namespace snake_vision {

/** @brief A fit or evaluation that cannot be done (too few points, a degenerate cloud, non-finite input). */
class SurfaceError : public std::runtime_error {
 public:
  /** @brief Builds the error. @param what description naming the problem */
  explicit SurfaceError(const std::string& what) : std::runtime_error("surface: " + what) {}
};

/** @brief Which base the height field is measured from. */
enum class BaseShape {
  kPlane,     ///< a plate, a flat wall
  kCylinder,  ///< a pipe (outer wall)
};

/** @brief Options of the surface fit (YAML map `surface:`). */
struct SurfaceFitOptions {
  BaseShape base = BaseShape::kPlane;                   ///< `base: plane | cylinder`
  double knot_spacing = 0.02;                           ///< m between knots along u and v (`knot_spacing`)
  int max_control_points = 40;                          ///< per direction (`max_control_points`), 4 ... 200
  double smoothing = 1.0;                               ///< weight of the bending term, relative to the data term
  Eigen::Vector3d axis_hint = Eigen::Vector3d::Zero();  ///< cylinder: approximate axis direction (0: from the cloud)
  int cylinder_iterations = 30;                         ///< Levenberg-Marquardt iterations of the base cylinder
  double support_cell = 0.01;                           ///< m, cell of the support mask (where the fit has data)
  /// least toe angle (deg) of a weld cap found in the data whose toes become creases (`crease_angle_deg`, 0: none)
  double crease_angle_deg = 10.0;

  /** @brief Throws snake_common::OptionsError naming the first invalid key. @param prefix key prefix */
  void validate(const std::string& prefix = "surface") const;
};

/** @brief SurfaceFitOptions of a `surface:` map (every key optional). @param map reader of the map */
SurfaceFitOptions loadSurfaceFitOptions(const snake_common::OptionsReader& map);

/** @brief The base of the height field: a plane or a cylinder. */
struct SurfaceBase {
  BaseShape shape = BaseShape::kPlane;                ///< plane or cylinder
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   ///< plane: a point on it; cylinder: a point on the axis
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();      ///< plane: u direction; cylinder: t = 0 direction (unit, _|_ a)
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();      ///< plane: v direction; cylinder: t = 90 deg direction
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< plane: outward normal; cylinder: axis direction a
  double radius = 0.0;                                ///< cylinder: base radius r (m)

  /** @brief (u, v, h) of a point (the base's inverse map). @param p point */
  Eigen::Vector3d coordinates(const Eigen::Vector3d& p) const;
  /** @brief The point of (u, v, h). @param u @param v @param h */
  Eigen::Vector3d point(double u, double v, double h) const;
};

/** @brief Least-squares plane through points: origin at the centroid, outward normal towards @p viewpoint. */
SurfaceBase fitBasePlane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint);
/**
 * @brief Least-squares cylinder (Levenberg-Marquardt on axis direction, axis point and radius, from the principal
 *        axes of the cloud or @p axis_hint); throws SurfaceError when it does not converge to a finite radius.
 * @param points cloud @param axis_hint approximate axis direction (zero: the cloud's direction of largest spread)
 * @param iterations LM iterations
 */
SurfaceBase fitBaseCylinder(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& axis_hint,
                            int iterations);

/** @brief The surface at one parameter: point, outward normal, tangents, principal curvatures and directions. */
struct SurfacePoint {
  double u = 0.0, v = 0.0;                            ///< parameters (m)
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< S(u, v)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal
  Eigen::Vector3d du = Eigen::Vector3d::UnitX();      ///< dS/du
  Eigen::Vector3d dv = Eigen::Vector3d::UnitY();      ///< dS/dv
  double k1 = 0.0, k2 = 0.0;                          ///< principal curvatures (1/m), |k1| >= |k2|
  Eigen::Vector3d dir1 = Eigen::Vector3d::UnitX();    ///< principal direction of k1 (unit, tangent)
  Eigen::Vector3d dir2 = Eigen::Vector3d::UnitY();    ///< principal direction of k2
  bool supported = true;                              ///< false: no data near (u, v): an extrapolated value
};

/** @brief Residuals of a fit: point-to-surface distance along the base's height direction. */
struct FitReport {
  std::size_t points = 0;            ///< points used
  double rms = 0.0;                  ///< m
  double p95 = 0.0;                  ///< m, 95th percentile of |residual|
  double max = 0.0;                  ///< m
  int control_u = 0, control_v = 0;  ///< control net size
  std::vector<double> creases_u;     ///< u of the creases found (lines of constant u: C0 there), m
  std::vector<double> creases_v;     ///< v of the creases found (lines of constant v), m
};

/** @brief A triangle mesh of the surface (for rviz). */
struct SurfaceMesh {
  std::vector<Eigen::Vector3d> vertices;      ///< points on the surface
  std::vector<Eigen::Vector3d> normals;       ///< outward normals
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, counter-clockwise seen from outside
};

/** @brief The fitted surface. */
class BSplineSurface {
 public:
  /**
   * @brief Fits the surface to a cloud of the part.
   * @param points at least 16 finite points of the part
   * @param options fit options (validated)
   * @param viewpoint a point on the side the points were seen from (a camera position): the outward side of a plane
   * @param report residuals when not null
   * @throws SurfaceError naming the problem (too few points, a degenerate cloud, non-finite values)
   */
  static BSplineSurface fit(const std::vector<Eigen::Vector3d>& points, const SurfaceFitOptions& options,
                            const Eigen::Vector3d& viewpoint, FitReport* report = nullptr);

  /** @brief The surface at (u, v) (clamped to the parameter range). @param u @param v */
  SurfacePoint at(double u, double v) const;
  /**
   * @brief The surface point nearest to @p p (Gauss-Newton from the base's coordinates; clamped to the range).
   * @param p point @param distance signed distance along the normal when not null (> 0 outside)
   */
  SurfacePoint closest(const Eigen::Vector3d& p, double* distance = nullptr) const;
  /** @brief Whether the fit had data in the support cell of (u, v) (support_cell square in u, v). @param u @param v */
  bool supported(double u, double v) const;
  /** @brief Parameter range. */
  double uMin() const { return u_knots_.front(); }
  double uMax() const { return u_knots_.back(); }   ///< @copydoc uMin
  double vMin() const { return v_knots_.front(); }  ///< @copydoc uMin
  double vMax() const { return v_knots_.back(); }   ///< @copydoc uMin
  /** @brief The base. */
  const SurfaceBase& base() const { return base_; }
  /** @brief Height of (u, v) above the base (m). @param u @param v */
  double height(double u, double v) const;
  /** @brief A mesh with about @p step between vertices, over the supported part only. @param step m */
  SurfaceMesh mesh(double step) const;

 private:
  void heightDerivatives(double u, double v, double out[6]) const;  // h, h_u, h_v, h_uu, h_uv, h_vv

  SurfaceBase base_;
  std::vector<double> u_knots_, v_knots_;
  int nu_ = 0, nv_ = 0;
  std::vector<double> control_;  // nu_ x nv_, index i * nv_ + j
  double cell_ = 0.01;
  int mask_nu_ = 0, mask_nv_ = 0;
  std::vector<char> mask_;  // support mask over the parameter range
};

}  // namespace snake_vision
