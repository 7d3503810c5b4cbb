#include "core/sim/render/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/common/input_error.hpp"

namespace drawerbench::sim::render {

Eigen::Vector3f Texture::at(float u, float v) const {
  if (width <= 0 || height <= 0) return Eigen::Vector3f::Zero();
  const int x = std::clamp(static_cast<int>(u * static_cast<float>(width)), 0, width - 1);
  const int y = std::clamp(static_cast<int>(v * static_cast<float>(height)), 0, height - 1);
  return rgb[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
             static_cast<std::size_t>(x)];
}

TriangleMesh textured_plane(const Eigen::Isometry3d& pose, double size_x, double size_y,
                            std::shared_ptr<const Texture> texture) {
  TriangleMesh m;
  const double hx = size_x / 2.0, hy = size_y / 2.0;
  const Eigen::Vector3d corners[4] = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
  for (const auto& c : corners) m.vertices.push_back((pose * c).cast<float>());
  m.uv = {{0.f, 0.f}, {1.f, 0.f}, {1.f, 1.f}, {0.f, 1.f}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.texture = std::move(texture);
  return m;
}

std::shared_ptr<const Texture> chessboard_texture(int squares_x, int squares_y,
                                                  int pixels_per_square) {
  if (squares_x < 2 || squares_y < 2 || squares_x > 100 || squares_y > 100 ||
      pixels_per_square < 2 || pixels_per_square > 1000) {
    throw std::invalid_argument("chessboard: squares must be 2..100 and pixels per square 2..1000");
  }
  auto t = std::make_shared<Texture>();
  t->width = squares_x * pixels_per_square;
  t->height = squares_y * pixels_per_square;
  t->rgb.resize(static_cast<std::size_t>(t->width) * static_cast<std::size_t>(t->height));
  for (int y = 0; y < t->height; ++y) {
    for (int x = 0; x < t->width; ++x) {
      const bool black = ((x / pixels_per_square) + (y / pixels_per_square)) % 2 == 0;
      t->rgb[static_cast<std::size_t>(y) * static_cast<std::size_t>(t->width) +
             static_cast<std::size_t>(x)] = Eigen::Vector3f::Constant(black ? 0.03f : 0.9f);
    }
  }
  return t;
}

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
