#include "core/sim/render/urdf_model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/common/input_error.hpp"

namespace drawerbench::sim::render {

namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& p, double scale) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = scale * Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

// PartNet-Mobility's <limit> elements carry only lower and upper; urdfdom insists on effort and
// velocity. The camera needs neither, so missing ones are added as 0 before parsing.
std::string with_complete_limits(std::string xml) {
  std::size_t at = 0;
  while ((at = xml.find("<limit", at)) != std::string::npos) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) break;
    std::string tag = xml.substr(at, end - at);
    const bool self_closing = !tag.empty() && tag.back() == '/';
    if (self_closing) tag.pop_back();
    if (tag.find("effort") == std::string::npos) tag += " effort=\"0\"";
    if (tag.find("velocity") == std::string::npos) tag += " velocity=\"0\"";
    if (self_closing) tag += "/";
    xml.replace(at, end - at, tag);
    at += tag.size() + 1;
  }
  return xml;
}

}  // namespace

UrdfModel UrdfModel::load(const std::filesystem::path& path, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InputError(path.string(), "scale", std::to_string(scale), "use a positive scale");
  }
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string(), "", "no such URDF file", "check the path");
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(with_complete_limits(text.str()));
  if (!model || !model->getRoot()) {
    throw InputError(
        path.string(), "", "not a valid URDF model (see the parser's message above)",
        "check the XML, the link and joint names and that every joint names existing links");
  }
  UrdfModel out;
  out.scale_ = scale;
  out.root_ = model->getRoot()->name;
  const std::filesystem::path dir = path.parent_path();
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  std::sort(links.begin(), links.end(),
            [](const auto& a, const auto& b) { return a->name < b->name; });
  for (const auto& l : links) {
    Link link;
    link.name = l->name;
    for (const auto& v : l->visual_array) {
      if (!v || !v->geometry) continue;
      const Eigen::Isometry3d origin = to_isometry(v->origin, scale);
      TriangleMesh m;
      switch (v->geometry->type) {
        case urdf::Geometry::MESH: {
          const auto* mesh = static_cast<const urdf::Mesh*>(v->geometry.get());
          std::string file = mesh->filename;
          if (file.rfind("file://", 0) == 0) file = file.substr(7);
          if (file.rfind("package://", 0) == 0) {
            throw InputError(path.string(), "link " + l->name,
                             "mesh \"" + mesh->filename + "\" uses a ROS package path",
                             "give the mesh relative to the URDF file");
          }
          const std::filesystem::path mesh_path =
              std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : dir / file;
          if (mesh_path.extension() != ".obj") {
            throw InputError(path.string(), "link " + l->name,
                             "mesh \"" + mesh->filename + "\" is not an OBJ file",
                             "convert it to Wavefront OBJ");
          }
          m = load_obj(mesh_path);
          const Eigen::Vector3f s(static_cast<float>(mesh->scale.x * scale),
                                  static_cast<float>(mesh->scale.y * scale),
                                  static_cast<float>(mesh->scale.z * scale));
          for (auto& p : m.vertices) p = p.cwiseProduct(s);
          break;
        }
        case urdf::Geometry::BOX: {
          const auto* box = static_cast<const urdf::Box*>(v->geometry.get());
          m = box_mesh(Eigen::Isometry3d::Identity(),
                       scale * Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z));
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto* c = static_cast<const urdf::Cylinder*>(v->geometry.get());
          const double h = scale * c->length / 2.0;
          m = capsule_mesh(Eigen::Vector3d(0, 0, -h), Eigen::Vector3d(0, 0, h), scale * c->radius);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto* sp = static_cast<const urdf::Sphere*>(v->geometry.get());
          m = capsule_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), scale * sp->radius);
          break;
        }
      }
      m.transform(origin);
      link.mesh.append(m);
    }
    out.links_.push_back(std::move(link));
  }
  std::vector<urdf::JointSharedPtr> joints;
  for (const auto& [name, j] : model->joints_) joints.push_back(j);
  for (const auto& j : joints) {
    Joint joint;
    joint.name = j->name;
    joint.parent = j->parent_link_name;
    joint.child = j->child_link_name;
    joint.origin = to_isometry(j->parent_to_joint_origin_transform, scale);
    joint.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    if (joint.axis.norm() < 1e-9) joint.axis = Eigen::Vector3d::UnitX();
    joint.axis.normalize();
    switch (j->type) {
      case urdf::Joint::PRISMATIC:
        joint.type = Joint::Type::kPrismatic;
        break;
      case urdf::Joint::REVOLUTE:
        joint.type = Joint::Type::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        joint.type = Joint::Type::kContinuous;
        break;
      default:
        joint.type = Joint::Type::kFixed;  // fixed, floating and planar are held still
    }
    if (j->limits) {
      joint.lower = j->limits->lower * (joint.type == Joint::Type::kPrismatic ? scale : 1.0);
      joint.upper = j->limits->upper * (joint.type == Joint::Type::kPrismatic ? scale : 1.0);
    }
    out.joints_.push_back(joint);
  }
  return out;
}

const UrdfModel::Joint* UrdfModel::joint(const std::string& name) const {
  for (const Joint& j : joints_) {
    if (j.name == name) return &j;
  }
  return nullptr;
}

const TriangleMesh* UrdfModel::link_mesh(const std::string& name) const {
  for (const Link& l : links_) {
    if (l.name == name && !l.mesh.triangles.empty()) return &l.mesh;
  }
  return nullptr;
}

std::map<std::string, Eigen::Isometry3d> UrdfModel::link_poses(
    const std::map<std::string, double>& positions) const {
  std::map<std::string, Eigen::Isometry3d> poses;
  poses[root_] = Eigen::Isometry3d::Identity();
  // Joints in tree order: repeat until every reachable child is placed.
  bool placed = true;
  while (placed) {
    placed = false;
    for (const Joint& j : joints_) {
      if (poses.count(j.child) || !poses.count(j.parent)) continue;
      double q = 0.0;
      if (auto it = positions.find(j.name); it != positions.end()) q = it->second;
      if (j.type == Joint::Type::kPrismatic || j.type == Joint::Type::kRevolute) {
        q = std::clamp(q, std::min(j.lower, j.upper), std::max(j.lower, j.upper));
      }
      Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
      if (j.type == Joint::Type::kPrismatic) motion.translation() = q * j.axis;
      if (j.type == Joint::Type::kRevolute || j.type == Joint::Type::kContinuous) {
        motion.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
      }
      poses[j.child] = poses[j.parent] * j.origin * motion;
      placed = true;
    }
  }
  return poses;
}

std::vector<TriangleMesh> UrdfModel::meshes(const Eigen::Isometry3d& pose,
                                            const std::map<std::string, double>& positions,
                                            std::uint32_t first_label,
                                            const std::string& prefix) const {
  const auto poses = link_poses(positions);
  std::vector<TriangleMesh> out;
  std::uint32_t label = first_label;
  for (const Link& l : links_) {
    if (l.mesh.triangles.empty()) continue;
    const auto it = poses.find(l.name);
    if (it == poses.end()) continue;
    TriangleMesh m = l.mesh;
    m.transform(pose * it->second);
    m.name = prefix + "/" + l.name;
    m.label = label++;
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace drawerbench::sim::render
