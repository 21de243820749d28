#include "snake_vision/capture_io.h"

#include <pcl/PolygonMesh.h>
#include <pcl/common/point_tests.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/kdtree/kdtree_flann.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace snake_vision {

namespace {

void writePose(std::ostream& o, const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.rotation());
  o << ' ' << p.translation().x() << ' ' << p.translation().y() << ' ' << p.translation().z() << ' ' << q.x() << ' '
    << q.y() << ' ' << q.z() << ' ' << q.w();
}

bool readPose(std::istream& in, Eigen::Isometry3d* p) {
  double v[7];
  for (double& x : v)
    if (!(in >> x) || !std::isfinite(x)) return false;
  Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::fabs(q.norm() - 1.0) > 1e-4) return false;
  *p = Eigen::Isometry3d::Identity();
  p->linear() = q.normalized().toRotationMatrix();
  p->translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return true;
}

bool safeId(const std::string& id) {
  if (id.empty()) return false;
  for (char c : id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

void writeCapture(const std::string& dir, const Capture& c) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("capture: cannot create " + dir + ": " + ec.message());
  const std::string poses = dir + "/poses.txt";
  std::ofstream f(poses);
  if (!f) throw std::runtime_error("capture: cannot write " + poses);
  f << std::setprecision(17);  // doubles round-trip exactly: a re-run starts from the very same poses
  f << "# snake_vision capture: one line per view, poses world_T_optical as x y z qx qy qz qw\n";
  f << "# view <id> <file> <used> <FK pose> <registered pose> [reason the view was left out]\n";
  f << "frame " << c.frame << "\n";
  f << "hand_eye";
  writePose(f, c.hand_eye);
  f << "\n";
  for (const CapturedView& v : c.views) {
    if (!safeId(v.id)) throw std::runtime_error("capture: view id '" + v.id + "' is not a plain file name");
    const std::string file = v.id + ".pcd";
    if (!v.cloud) throw std::runtime_error("capture: view " + v.id + " has no cloud");
    if (pcl::io::savePCDFileBinary(dir + "/" + file, *v.cloud) != 0)
      throw std::runtime_error("capture: cannot write " + dir + "/" + file);
    f << "view " << v.id << ' ' << file << ' ' << (v.used ? 1 : 0);
    writePose(f, v.fk_pose);
    writePose(f, v.registered_pose);
    std::string reason = v.reason;
    for (char& ch : reason)
      if (ch == '\n' || ch == '\r') ch = ' ';
    if (!reason.empty()) f << ' ' << reason;
    f << "\n";
  }
  if (c.merged && !c.merged->empty() && pcl::io::savePCDFileBinary(dir + "/merged.pcd", *c.merged) != 0)
    throw std::runtime_error("capture: cannot write " + dir + "/merged.pcd");
  if (!f) throw std::runtime_error("capture: cannot write " + poses);
}

Capture readCapture(const std::string& dir) {
  const std::string poses = dir + "/poses.txt";
  std::ifstream f(poses);
  if (!f) throw std::runtime_error("capture: cannot read " + poses);
  Capture c;
  std::string line;
  int n = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("capture: " + poses + ":" + std::to_string(n) + ": " + what);
  };
  while (std::getline(f, line)) {
    ++n;
    std::istringstream in(line);
    std::string word;
    if (!(in >> word) || word[0] == '#') continue;
    if (word == "frame") {
      if (!(in >> c.frame)) fail("frame without a name");
    } else if (word == "hand_eye") {
      if (!readPose(in, &c.hand_eye)) fail("hand_eye needs x y z qx qy qz qw (a unit quaternion)");
    } else if (word == "view") {
      CapturedView v;
      std::string file;
      int used = 0;
      if (!(in >> v.id >> file >> used) || (used != 0 && used != 1)) fail("view needs <id> <file> <used 0|1>");
      if (!readPose(in, &v.fk_pose)) fail("view " + v.id + ": bad FK pose");
      if (!readPose(in, &v.registered_pose)) fail("view " + v.id + ": bad registered pose");
      v.used = used == 1;
      std::getline(in, v.reason);
      const auto b = v.reason.find_first_not_of(' ');
      v.reason = b == std::string::npos ? "" : v.reason.substr(b);
      if (file.find('/') != std::string::npos) fail("view " + v.id + ": the file must lie beside poses.txt");
      v.cloud.reset(new Cloud);
      if (pcl::io::loadPCDFile(dir + "/" + file, *v.cloud) != 0) fail("cannot read " + dir + "/" + file);
      c.views.push_back(v);
    } else {
      fail("unknown record '" + word + "'");
    }
  }
  if (c.views.empty()) throw std::runtime_error("capture: " + poses + " lists no view");
  if (std::filesystem::exists(dir + "/merged.pcd")) {
    c.merged.reset(new Cloud);
    if (pcl::io::loadPCDFile(dir + "/merged.pcd", *c.merged) != 0)
      throw std::runtime_error("capture: cannot read " + dir + "/merged.pcd");
  }
  return c;
}

void writePartModel(const std::string& dir, const Cloud& part, const BSplineSurface& surface, const FitReport& fit,
                    const SurfaceMesh& mesh, const std::string& frame) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("part model: cannot create " + dir + ": " + ec.message());
  if (!part.empty() && pcl::io::savePCDFileBinary(dir + "/part.pcd", part) != 0)
    throw std::runtime_error("part model: cannot write " + dir + "/part.pcd");
  pcl::PointCloud<pcl::PointNormal> vertices;
  vertices.reserve(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    pcl::PointNormal q;
    q.getVector3fMap() = mesh.vertices[i].cast<float>();
    q.getNormalVector3fMap() = mesh.normals[i].cast<float>();
    q.curvature = 0.0f;
    vertices.push_back(q);
  }
  pcl::PolygonMesh m;
  pcl::toPCLPointCloud2(vertices, m.cloud);
  m.polygons.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    pcl::Vertices v;
    using Index = decltype(v.vertices)::value_type;
    v.vertices = {static_cast<Index>(t[0]), static_cast<Index>(t[1]), static_cast<Index>(t[2])};
    m.polygons.push_back(v);
  }
  if (pcl::io::savePLYFileBinary(dir + "/surface.ply", m) != 0)
    throw std::runtime_error("part model: cannot write " + dir + "/surface.ply");
  const std::string yaml = dir + "/surface.yaml";
  std::ofstream f(yaml);
  if (!f) throw std::runtime_error("part model: cannot write " + yaml);
  const SurfaceBase& b = surface.base();
  auto vec = [&f](const Eigen::Vector3d& x) { f << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]"; };
  f << std::setprecision(17);
  f << "# snake_vision part surface: tensor-product cubic B-spline height field over the base (m, frame below);\n"
    << "# the mesh is surface.ply, the part's points part.pcd\n";
  f << "frame: " << frame << "\nbase:\n  shape: " << (b.shape == BaseShape::kCylinder ? "cylinder" : "plane")
    << "\n  origin: ";
  vec(b.origin);
  f << "\n  e1: ";
  vec(b.e1);
  f << "\n  e2: ";
  vec(b.e2);
  f << "\n  normal: ";
  vec(b.normal);
  f << "\n  radius: " << b.radius << "\nparameters: {u: [" << surface.uMin() << ", " << surface.uMax() << "], v: ["
    << surface.vMin() << ", " << surface.vMax() << "]}\n";
  f << "fit: {points: " << fit.points << ", rms_m: " << fit.rms << ", p95_m: " << fit.p95 << ", max_m: " << fit.max
    << ", control_u: " << fit.control_u << ", control_v: " << fit.control_v << "}\n";
  f << "mesh: {vertices: " << mesh.vertices.size() << ", triangles: " << mesh.triangles.size() << "}\n";
  if (!f) throw std::runtime_error("part model: cannot write " + yaml);
}

double farthestFrom(const Cloud& cloud, const Cloud& reference) {
  if (cloud.empty()) return 0.0;
  if (reference.empty()) return std::numeric_limits<double>::infinity();
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(reference.makeShared());
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  double worst = 0.0;
  for (const auto& p : cloud) {
    if (!pcl::isFinite(p)) continue;
    if (tree.nearestKSearch(p, 1, idx, d2) != 1) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, std::sqrt(static_cast<double>(d2[0])));
  }
  return worst;
}

void applyRegistration(const RegistrationResult& r, Capture* c) {
  for (std::size_t i = 0; i < c->views.size() && i < r.views.size(); ++i) {
    c->views[i].registered_pose = r.views[i].pose;
    c->views[i].used = r.views[i].used;
    c->views[i].reason = r.views[i].reason;
  }
  c->merged = r.merged;
}

}  // namespace snake_vision
