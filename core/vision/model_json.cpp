#include "core/vision/model_json.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/common/input_error.hpp"

namespace drawerbench::vision {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json matrix(const Eigen::Matrix4d& M) {
  nlohmann::json T = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) T.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return T;
}

nlohmann::json optional_vec(const std::optional<Eigen::Vector3d>& v) {
  return v ? vec(*v) : nlohmann::json(nullptr);
}

constexpr const char* kSideNames[4] = {"-y", "+y", "-z", "+z"};

nlohmann::json side_names(const DarkNeighbours& sides) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) {
    if (sides[static_cast<std::size_t>(i)]) out.push_back(kSideNames[i]);
  }
  return out;
}

nlohmann::json hypothesis_json(const Hypothesis& h) {
  nlohmann::json j = {{"class", to_string(h.cls)},        {"score", h.score},
                      {"moving_points", h.moving_points}, {"travel_m", h.travel_m},
                      {"angle_rad", h.angle_rad},         {"width_m", h.width_m},
                      {"height_m", h.height_m},           {"centre_C", vec(h.centre_C)},
                      {"normal_C", vec(h.normal_C)},      {"verdict", h.verdict}};
  if (!h.states.empty()) {  // the model it would be (accept_hypothesis)
    j["T_C_A"] = matrix(h.T_C_A);
    j["states"] = h.states;
    j["handle_C"] = optional_vec(h.handle_C);
    if (h.hinge_point_C) j["hinge_point_C"] = vec(*h.hinge_point_C);
    if (h.hinge_axis_C) j["hinge_axis_C"] = vec(*h.hinge_axis_C);
    if (h.front_without_depth) {
      j["front_without_depth"] = true;
      j["front_thickness_m"] = h.front_thickness_m;
      j["dark_neighbour_sides"] = side_names(h.dark_neighbours);
    }
  }
  return j;
}

}  // namespace

nlohmann::json model_to_json(const DetectionResult& m) {
  const nlohmann::json T = matrix(m.T_C_A);
  nlohmann::json hyps = nlohmann::json::array();
  for (const auto& h : m.hypotheses) hyps.push_back(hypothesis_json(h));
  nlohmann::json j = {{"format", "drawerbench-model"},
                      {"version", 1},
                      {"class", to_string(m.cls)},
                      {"reason", m.reason},
                      {"confidence", m.confidence},
                      {"T_C_A", T},
                      {"width_m", m.width_m},
                      {"height_m", m.height_m},
                      {"opening_direction_C", vec(m.opening_direction_C)},
                      {"states_m", m.states_m},
                      {"handle_C", m.handle_C ? vec(*m.handle_C) : nlohmann::json(nullptr)},
                      {"hypotheses", hyps},
                      {"seconds", m.seconds}};
  if (m.front_without_depth) {
    j["front_without_depth"] = true;
    j["front_thickness_m"] = m.front_thickness_m;
    j["dark_neighbour_sides"] = side_names(m.dark_neighbours);
  }
  if (m.accepted_hypothesis >= 0) j["accepted_hypothesis"] = m.accepted_hypothesis;
  if (m.cls == ArticulationClass::kDoor) {
    j["states_rad"] = m.states_rad;
    j["hinge_point_C"] = m.hinge_point_C ? vec(*m.hinge_point_C) : nlohmann::json(nullptr);
    j["hinge_axis_C"] = m.hinge_axis_C ? vec(*m.hinge_axis_C) : nlohmann::json(nullptr);
  }
  return j;
}

DetectionResult read_model(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw InputError(path.string(), "", "cannot read the model file",
                     "write one with `drawerctl detect DEMO --out model.json`");
  }
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path.string(), "", std::string("not valid JSON: ") + e.what(),
                     "write the model with `drawerctl detect DEMO --out model.json`");
  }
  const auto fail = [&](const std::string& field, const std::string& problem) {
    throw InputError(path.string(), field, problem,
                     "write the model with `drawerctl detect DEMO --out model.json`");
  };
  if (!j.is_object() || j.value("format", "") != "drawerbench-model") {
    fail("format", "not a DrawerBench model (format must be \"drawerbench-model\")");
  }
  DetectionResult m;
  const auto class_of = [&](const nlohmann::json& v, const std::string& field) {
    const std::string cls = v.is_string() ? v.get<std::string>() : std::string();
    if (cls == "drawer") return ArticulationClass::kDrawer;
    if (cls == "door") return ArticulationClass::kDoor;
    if (cls != "unknown") fail(field, "must be drawer, door or unknown, not '" + cls + "'");
    return ArticulationClass::kUnknown;
  };
  m.cls = class_of(j.value("class", nlohmann::json("")), "class");
  const auto number = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(field, "must be a finite number");
    return v.get<double>();
  };
  const auto vector3 = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_array() || v.size() != 3) fail(field, "must be [x, y, z]");
    return Eigen::Vector3d(number(v[0], field + "[0]"), number(v[1], field + "[1]"),
                           number(v[2], field + "[2]"));
  };
  const auto frame = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_array() || v.size() != 4) fail(field, "must be a 4x4 matrix (4 rows of 4 numbers)");
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r) {
      const auto& row = v[static_cast<std::size_t>(r)];
      const std::string name = field + "[" + std::to_string(r) + "]";
      if (!row.is_array() || row.size() != 4) fail(name, "must have 4 numbers");
      for (int c = 0; c < 4; ++c) {
        T(r, c) = number(row[static_cast<std::size_t>(c)], name + "[" + std::to_string(c) + "]");
      }
    }
    const Eigen::Matrix3d R = T.block<3, 3>(0, 0);
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
      fail(field, "its rotation is not orthonormal with determinant +1");
    }
    return T;
  };
  // Optional (older files have none): the sides, named -y, +y, -z, +z, once each.
  const auto sides = [&](const nlohmann::json& parent, const std::string& field) {
    DarkNeighbours out{};
    if (!parent.contains("dark_neighbour_sides")) return out;
    const auto& v = parent["dark_neighbour_sides"];
    if (!v.is_array()) fail(field, "must be a list of sides (\"-y\", \"+y\", \"-z\", \"+z\")");
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string name = v[i].is_string() ? v[i].get<std::string>() : std::string("?");
      const auto at = std::find(std::begin(kSideNames), std::end(kSideNames), name);
      if (at == std::end(kSideNames)) {
        fail(field + "[" + std::to_string(i) + "]",
             "must be one of \"-y\", \"+y\", \"-z\", \"+z\", not '" + name + "'");
      }
      out[static_cast<std::size_t>(at - std::begin(kSideNames))] = true;
    }
    return out;
  };
  const auto numbers = [&](const nlohmann::json& v, const std::string& field) {
    std::vector<double> out;
    if (!v.is_array()) fail(field, "must be a list of numbers");
    for (std::size_t i = 0; i < v.size(); ++i) {
      out.push_back(number(v[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  };
  m.T_C_A = frame(j.value("T_C_A", nlohmann::json()), "T_C_A");
  m.width_m = number(j.value("width_m", nlohmann::json()), "width_m");
  m.height_m = number(j.value("height_m", nlohmann::json()), "height_m");
  if (m.cls != ArticulationClass::kUnknown && !(m.width_m > 0 && m.height_m > 0)) {
    fail("width_m", "width and height must be positive");
  }
  m.confidence = number(j.value("confidence", nlohmann::json(0.0)), "confidence");
  m.reason = j.value("reason", "");
  if (j.contains("states_m") && j["states_m"].is_array()) {
    for (std::size_t i = 0; i < j["states_m"].size(); ++i) {
      m.states_m.push_back(number(j["states_m"][i], "states_m[" + std::to_string(i) + "]"));
    }
  }
  if (m.cls == ArticulationClass::kDoor) {
    if (j.contains("states_rad") && j["states_rad"].is_array()) {
      for (std::size_t i = 0; i < j["states_rad"].size(); ++i) {
        m.states_rad.push_back(number(j["states_rad"][i], "states_rad[" + std::to_string(i) + "]"));
      }
    }
    m.hinge_point_C = vector3(j.value("hinge_point_C", nlohmann::json()), "hinge_point_C");
    m.hinge_axis_C = vector3(j.value("hinge_axis_C", nlohmann::json()), "hinge_axis_C");
  }
  if (j.contains("handle_C") && !j["handle_C"].is_null())
    m.handle_C = vector3(j["handle_C"], "handle_C");
  if (j.contains("front_without_depth")) {
    if (!j["front_without_depth"].is_boolean())
      fail("front_without_depth", "must be true or false");
    m.front_without_depth = j["front_without_depth"].get<bool>();
  }
  if (m.front_without_depth) {
    m.front_thickness_m =
        number(j.value("front_thickness_m", nlohmann::json()), "front_thickness_m");
    if (!(m.front_thickness_m > 0.0 && m.front_thickness_m <= 0.1)) {
      fail("front_thickness_m", "must be a board thickness in metres, above 0 and at most 0.1");
    }
    m.dark_neighbours = sides(j, "dark_neighbour_sides");
  }
  if (j.contains("opening_direction_C")) {
    m.opening_direction_C = vector3(j["opening_direction_C"], "opening_direction_C");
  }
  // The hypotheses (older files have them without the models they would be).
  if (j.contains("hypotheses")) {
    const auto& list = j["hypotheses"];
    if (!list.is_array()) fail("hypotheses", "must be a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const auto& e = list[i];
      const std::string at = "hypotheses[" + std::to_string(i) + "]";
      if (!e.is_object()) fail(at, "must be an object");
      Hypothesis h;
      h.cls = class_of(e.value("class", nlohmann::json("")), at + ".class");
      h.score = number(e.value("score", nlohmann::json(0.0)), at + ".score");
      h.moving_points = static_cast<int>(
          number(e.value("moving_points", nlohmann::json(0)), at + ".moving_points"));
      h.travel_m = number(e.value("travel_m", nlohmann::json(0.0)), at + ".travel_m");
      h.angle_rad = number(e.value("angle_rad", nlohmann::json(0.0)), at + ".angle_rad");
      h.width_m = number(e.value("width_m", nlohmann::json(0.0)), at + ".width_m");
      h.height_m = number(e.value("height_m", nlohmann::json(0.0)), at + ".height_m");
      if (e.contains("centre_C")) h.centre_C = vector3(e["centre_C"], at + ".centre_C");
      if (e.contains("normal_C")) h.normal_C = vector3(e["normal_C"], at + ".normal_C");
      h.verdict = e.value("verdict", "");
      if (e.contains("states")) {
        h.states = numbers(e["states"], at + ".states");
        h.T_C_A = frame(e.value("T_C_A", nlohmann::json()), at + ".T_C_A");
        if (e.contains("handle_C") && !e["handle_C"].is_null())
          h.handle_C = vector3(e["handle_C"], at + ".handle_C");
        if (e.contains("hinge_point_C"))
          h.hinge_point_C = vector3(e["hinge_point_C"], at + ".hinge_point_C");
        if (e.contains("hinge_axis_C"))
          h.hinge_axis_C = vector3(e["hinge_axis_C"], at + ".hinge_axis_C");
        h.front_without_depth = e.value("front_without_depth", false);
        if (h.front_without_depth) {
          h.front_thickness_m =
              number(e.value("front_thickness_m", nlohmann::json()), at + ".front_thickness_m");
          h.dark_neighbours = sides(e, at + ".dark_neighbour_sides");
        }
      }
      m.hypotheses.push_back(std::move(h));
    }
  }
  if (j.contains("accepted_hypothesis")) {
    const double k = number(j["accepted_hypothesis"], "accepted_hypothesis");
    if (k < 0 || k >= static_cast<double>(m.hypotheses.size()) || k != std::floor(k)) {
      fail("accepted_hypothesis", "must be the index of one of the file's hypotheses");
    }
    m.accepted_hypothesis = static_cast<int>(k);
  }
  return m;
}

}  // namespace drawerbench::vision
