#include "core/sim/render/mesh.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/input_error.hpp"

namespace drawerbench::sim::render {

void TriangleMesh::transform(const Eigen::Isometry3d& pose) {
  const Eigen::Isometry3f p = pose.cast<float>();
  for (auto& v : vertices) v = p * v;
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

TriangleMesh box_mesh(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = size / 2.0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
    m.vertices.push_back((pose * c).cast<float>());
  }
  // Faces as corner quads (outward normals): -x, +x, -y, +y, -z, +z.
  const std::uint32_t quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TriangleMesh capsule_mesh(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                          int segments) {
  TriangleMesh m;
  Eigen::Vector3d axis = b - a;
  const double length = axis.norm();
  axis = length > 1e-12 ? Eigen::Vector3d(axis / length) : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d u = axis.unitOrthogonal();
  const Eigen::Vector3d v = axis.cross(u);
  const int rings = std::max(2, segments / 4);  // per hemisphere
  // Rings from the a-cap's pole to the b-cap's pole.
  std::vector<std::pair<double, double>> profile;  // (offset along axis from a, radius)
  for (int i = 0; i <= rings; ++i) {
    const double t = M_PI / 2.0 * (1.0 - static_cast<double>(i) / rings);
    profile.emplace_back(-radius * std::sin(t), radius * std::cos(t));
  }
  for (int i = 0; i <= rings; ++i) {
    const double t = M_PI / 2.0 * static_cast<double>(i) / rings;
    profile.emplace_back(length + radius * std::sin(t), radius * std::cos(t));
  }
  for (const auto& [off, r] : profile) {
    for (int k = 0; k < segments; ++k) {
      const double phi = 2.0 * M_PI * k / segments;
      m.vertices.push_back(
          (a + off * axis + r * (std::cos(phi) * u + std::sin(phi) * v)).cast<float>());
    }
  }
  const auto n = static_cast<std::uint32_t>(segments);
  for (std::uint32_t ring = 0; ring + 1 < profile.size(); ++ring) {
    for (std::uint32_t k = 0; k < n; ++k) {
      const std::uint32_t i0 = ring * n + k, i1 = ring * n + (k + 1) % n;
      const std::uint32_t j0 = i0 + n, j1 = i1 + n;
      m.triangles.push_back({i0, j1, j0});
      m.triangles.push_back({i0, i1, j1});
    }
  }
  return m;
}

TriangleMesh load_obj(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path.string(), "", "cannot open the OBJ mesh", "check the path");
  }
  TriangleMesh m;
  m.name = path.stem().string();
  std::string line;
  int line_no = 0;
  const auto fail = [&](const std::string& what) {
    throw InputError(path.string(), "line " + std::to_string(line_no), what,
                     "write v x y z and f i j k [...] records (1-based indices)");
  };
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    std::string tag;
    if (!(ss >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      double x, y, z;
      if (!(ss >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        fail("a vertex needs three finite coordinates");
      }
      m.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    } else if (tag == "f") {
      std::vector<std::uint32_t> idx;
      std::string item;
      while (ss >> item) {
        const std::string first = item.substr(0, item.find('/'));
        long long i = 0;
        try {
          std::size_t used = 0;
          i = std::stoll(first, &used);
          if (used != first.size()) fail("bad vertex index \"" + item + "\"");
        } catch (const std::logic_error&) {
          fail("bad vertex index \"" + item + "\"");
        }
        const auto count = static_cast<long long>(m.vertices.size());
        const long long resolved = i < 0 ? count + i : i - 1;
        if (i == 0 || resolved < 0 || resolved >= count) {
          fail("vertex index " + std::to_string(i) + " outside 1.." + std::to_string(count));
        }
        idx.push_back(static_cast<std::uint32_t>(resolved));
      }
      if (idx.size() < 3) fail("a face needs at least three vertices");
      for (std::size_t k = 1; k + 1 < idx.size(); ++k)
        m.triangles.push_back({idx[0], idx[k], idx[k + 1]});
    }
  }
  if (m.triangles.empty()) {
    throw InputError(path.string(), "", "the OBJ file has no faces", "export the mesh with faces");
  }
  return m;
}

}  // namespace drawerbench::sim::render
