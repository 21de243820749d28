#include "snake_world/mesh.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include "snake_world/errors.h"

namespace snake_world {

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const Eigen::Vector3i& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(offset));
}

void TriangleMesh::transform(const Eigen::Isometry3d& pose) {
  for (Eigen::Vector3d& v : vertices) v = pose * v;
}

bool TriangleMesh::bounds(Eigen::Vector3d* lower, Eigen::Vector3d* upper) const {
  if (vertices.empty()) return false;
  *lower = *upper = vertices.front();
  for (const Eigen::Vector3d& v : vertices) {
    *lower = lower->cwiseMin(v);
    *upper = upper->cwiseMax(v);
  }
  return true;
}

double TriangleMesh::volume() const {
  double sum = 0.0;
  for (const Eigen::Vector3i& t : triangles) sum += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]]));
  return sum / 6.0;
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    sum += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  }
  return sum;
}

int circleSegments(double radius, double chord_tolerance) {
  if (!(radius > 0.0) || !(chord_tolerance > 0.0) || chord_tolerance >= radius) return 8;
  const double step = 2.0 * std::acos(1.0 - chord_tolerance / radius);
  const int n = static_cast<int>(std::ceil(2.0 * M_PI / step));
  return std::clamp(n, 8, 4096);
}

namespace {

void addQuad(TriangleMesh* m, int a, int b, int c, int d) {
  m->triangles.emplace_back(a, b, c);
  m->triangles.emplace_back(a, c, d);
}

int addVertex(TriangleMesh* m, double x, double y, double z) {
  m->vertices.emplace_back(x, y, z);
  return static_cast<int>(m->vertices.size()) - 1;
}

/// Side wall of a cylinder of radius r between z0 and z1; outward normals unless inward.
void addCylinderWall(TriangleMesh* m, double r, double z0, double z1, int n, bool inward) {
  const int base = static_cast<int>(m->vertices.size());
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    addVertex(m, r * std::cos(a), r * std::sin(a), z0);
    addVertex(m, r * std::cos(a), r * std::sin(a), z1);
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    const int b0 = base + 2 * k, t0 = b0 + 1, b1 = base + 2 * k1, t1 = b1 + 1;
    if (inward) {
      addQuad(m, b0, t0, t1, b1);
    } else {
      addQuad(m, b0, b1, t1, t0);
    }
  }
}

/// Annulus (or disc when r_in == 0) in the plane z, normal +z when up.
void addAnnulus(TriangleMesh* m, double r_out, double r_in, double z, int n, bool up) {
  const int base = static_cast<int>(m->vertices.size());
  if (r_in <= 0.0) {
    const int c = addVertex(m, 0.0, 0.0, z);
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      addVertex(m, r_out * std::cos(a), r_out * std::sin(a), z);
    }
    for (int k = 0; k < n; ++k) {
      const int v0 = base + 1 + k, v1 = base + 1 + (k + 1) % n;
      if (up) {
        m->triangles.emplace_back(c, v0, v1);
      } else {
        m->triangles.emplace_back(c, v1, v0);
      }
    }
    return;
  }
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    addVertex(m, r_in * std::cos(a), r_in * std::sin(a), z);
    addVertex(m, r_out * std::cos(a), r_out * std::sin(a), z);
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    const int i0 = base + 2 * k, o0 = i0 + 1, i1 = base + 2 * k1, o1 = i1 + 1;
    if (up) {
      addQuad(m, i0, o0, o1, i1);
    } else {
      addQuad(m, i0, i1, o1, o0);
    }
  }
}

}  // namespace

TriangleMesh boxMesh(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    addVertex(&m, (i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  // Faces -x, +x, -y, +y, -z, +z, each wound counter-clockwise seen from outside.
  addQuad(&m, 0, 4, 6, 2);
  addQuad(&m, 1, 3, 7, 5);
  addQuad(&m, 0, 1, 5, 4);
  addQuad(&m, 2, 6, 7, 3);
  addQuad(&m, 0, 2, 3, 1);
  addQuad(&m, 4, 5, 7, 6);
  return m;
}

TriangleMesh cylinderMesh(double radius, double length, double chord_tolerance) {
  TriangleMesh m;
  const int n = circleSegments(radius, chord_tolerance);
  addCylinderWall(&m, radius, -0.5 * length, 0.5 * length, n, false);
  addAnnulus(&m, radius, 0.0, 0.5 * length, n, true);
  addAnnulus(&m, radius, 0.0, -0.5 * length, n, false);
  return m;
}

TriangleMesh tubeMesh(double outer_radius, double inner_radius, double length, double chord_tolerance) {
  TriangleMesh m;
  const int n = circleSegments(outer_radius, chord_tolerance);
  addCylinderWall(&m, outer_radius, -0.5 * length, 0.5 * length, n, false);
  addCylinderWall(&m, inner_radius, -0.5 * length, 0.5 * length, n, true);
  addAnnulus(&m, outer_radius, inner_radius, 0.5 * length, n, true);
  addAnnulus(&m, outer_radius, inner_radius, -0.5 * length, n, false);
  return m;
}

TriangleMesh sphereMesh(double radius, double chord_tolerance) {
  TriangleMesh m;
  const int n = circleSegments(radius, chord_tolerance);
  const int rings = std::max(4, n / 2);
  for (int i = 0; i <= rings; ++i) {
    const double polar = M_PI * i / rings;
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      addVertex(&m, radius * std::sin(polar) * std::cos(a), radius * std::sin(polar) * std::sin(a),
                radius * std::cos(polar));
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int k = 0; k < n; ++k) {
      const int k1 = (k + 1) % n;
      const int a = i * n + k, b = i * n + k1, c = (i + 1) * n + k1, d = (i + 1) * n + k;
      if (i > 0) m.triangles.emplace_back(a, d, b);
      if (i + 1 < rings) m.triangles.emplace_back(b, d, c);
    }
  }
  return m;
}

TriangleMesh planeMesh(double size_x, double size_y) {
  TriangleMesh m;
  addVertex(&m, -0.5 * size_x, -0.5 * size_y, 0.0);
  addVertex(&m, 0.5 * size_x, -0.5 * size_y, 0.0);
  addVertex(&m, 0.5 * size_x, 0.5 * size_y, 0.0);
  addVertex(&m, -0.5 * size_x, 0.5 * size_y, 0.0);
  addQuad(&m, 0, 1, 2, 3);
  return m;
}

TriangleMesh wallWithHoleMesh(double width, double height, double thickness, double hole_radius,
                              const Eigen::Vector2d& hole_center, double chord_tolerance) {
  const double hx = 0.5 * width, hy = 0.5 * height, hz = 0.5 * thickness;
  const Eigen::Vector2d c = hole_center;
  // The ring around the hole ends on a rectangle at most 2 radii from the centre; the rest of each face is four
  // plain rectangles.  Ring triangles that reach the far wall edges would be long slivers with large, overlapping
  // bounding boxes, which halve the ray-casting speed.
  const double x0 = std::max(-hx, c.x() - 2.0 * hole_radius), x1 = std::min(hx, c.x() + 2.0 * hole_radius);
  const double y0 = std::max(-hy, c.y() - 2.0 * hole_radius), y1 = std::min(hy, c.y() + 2.0 * hole_radius);

  // Angles around the hole centre: a uniform circle plus the four corners of the ring's rectangle, so that every
  // ring quad ends on one edge of that rectangle.
  const int n = circleSegments(hole_radius, chord_tolerance);
  std::vector<double> angles;
  for (int k = 0; k < n; ++k) angles.push_back(2.0 * M_PI * k / n);
  const Eigen::Vector2d corners[4] = {{x1, y1}, {x0, y1}, {x0, y0}, {x1, y0}};
  for (const Eigen::Vector2d& p : corners) {
    double a = std::atan2(p.y() - c.y(), p.x() - c.x());
    if (a < 0.0) a += 2.0 * M_PI;
    angles.push_back(a);
  }
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(), [](double a, double b) { return std::abs(a - b) < 1e-12; }),
               angles.end());
  const int m_count = static_cast<int>(angles.size());

  // Where the ray from c at angle a leaves the ring's rectangle (snapped onto the edge it leaves through).
  auto boundary = [&](double a) {
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    double t = std::numeric_limits<double>::infinity();
    int edge = -1;
    const double cand[4] = {d.x() > 1e-15 ? (x1 - c.x()) / d.x() : t, d.x() < -1e-15 ? (x0 - c.x()) / d.x() : t,
                            d.y() > 1e-15 ? (y1 - c.y()) / d.y() : t, d.y() < -1e-15 ? (y0 - c.y()) / d.y() : t};
    for (int e = 0; e < 4; ++e) {
      if (cand[e] < t) t = cand[e], edge = e;
    }
    Eigen::Vector2d p = c + t * d;
    if (edge == 0) p.x() = x1;
    if (edge == 1) p.x() = x0;
    if (edge == 2) p.y() = y1;
    if (edge == 3) p.y() = y0;
    return p;
  };

  TriangleMesh mesh;
  // Per angle: inner front, inner back, outer front, outer back.
  for (double a : angles) {
    const Eigen::Vector2d in = c + hole_radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    const Eigen::Vector2d out = boundary(a);
    addVertex(&mesh, in.x(), in.y(), hz);
    addVertex(&mesh, in.x(), in.y(), -hz);
    addVertex(&mesh, out.x(), out.y(), hz);
    addVertex(&mesh, out.x(), out.y(), -hz);
  }
  for (int k = 0; k < m_count; ++k) {
    const int k1 = (k + 1) % m_count;
    const int if0 = 4 * k, ib0 = if0 + 1, of0 = if0 + 2, ob0 = if0 + 3;
    const int if1 = 4 * k1, ib1 = if1 + 1, of1 = if1 + 2, ob1 = if1 + 3;
    addQuad(&mesh, if0, of0, of1, if1);  // front face (+z)
    addQuad(&mesh, ib0, ib1, ob1, ob0);  // back face (-z)
    addQuad(&mesh, if0, if1, ib1, ib0);  // hole wall, normals towards the hole axis
  }
  // Front and back rectangles between the ring's rectangle and the wall's edges.
  auto rectangle = [&mesh](double ax, double ay, double bx, double by, double z, bool front) {
    if (bx - ax < 1e-12 || by - ay < 1e-12) return;
    const int v0 = addVertex(&mesh, ax, ay, z), v1 = addVertex(&mesh, bx, ay, z);
    const int v2 = addVertex(&mesh, bx, by, z), v3 = addVertex(&mesh, ax, by, z);
    if (front) {
      addQuad(&mesh, v0, v1, v2, v3);
    } else {
      addQuad(&mesh, v0, v3, v2, v1);
    }
  };
  for (bool front : {true, false}) {
    const double z = front ? hz : -hz;
    rectangle(-hx, y1, hx, hy, z, front);   // above
    rectangle(-hx, -hy, hx, y0, z, front);  // below
    rectangle(-hx, y0, x0, y1, z, front);   // left
    rectangle(x1, y0, hx, y1, z, front);    // right
  }
  // Outer rim, corners counter-clockwise seen from +z.
  const Eigen::Vector2d rim[4] = {{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& p = rim[k];
    const Eigen::Vector2d& q = rim[(k + 1) % 4];
    const int pf = addVertex(&mesh, p.x(), p.y(), hz), pb = addVertex(&mesh, p.x(), p.y(), -hz);
    const int qf = addVertex(&mesh, q.x(), q.y(), hz), qb = addVertex(&mesh, q.x(), q.y(), -hz);
    addQuad(&mesh, pf, pb, qb, qf);
  }
  return mesh;
}

TriangleMesh loadMeshFile(const std::string& path, const Eigen::Vector3d& scale) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw WorldError("mesh '" + path + "': " + importer.GetErrorString());
  }
  TriangleMesh out;
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
      const int base = static_cast<int>(out.vertices.size());
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = transform * mesh->mVertices[v];
        out.vertices.emplace_back(scale.x() * p.x, scale.y() * p.y, scale.z() * p.z);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines carry no surface
        out.triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]);
      }
    }
    for (unsigned i = 0; i < node->mNumChildren; ++i) visit(node->mChildren[i], transform);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  if (out.triangles.empty()) throw WorldError("mesh '" + path + "': no triangles");
  return out;
}

}  // namespace snake_world
