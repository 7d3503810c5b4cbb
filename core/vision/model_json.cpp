#include "core/vision/model_json.hpp"

#include <fstream>

#include "core/common/input_error.hpp"

namespace drawerbench::vision {

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json hypothesis_json(const Hypothesis& h) {
  return {{"class", to_string(h.cls)},        {"score", h.score},
          {"moving_points", h.moving_points}, {"travel_m", h.travel_m},
          {"angle_rad", h.angle_rad},         {"width_m", h.width_m},
          {"height_m", h.height_m},           {"centre_C", vec(h.centre_C)},
          {"normal_C", vec(h.normal_C)},      {"verdict", h.verdict}};
}

}  // namespace

nlohmann::json model_to_json(const DetectionResult& m) {
  nlohmann::json T = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    T.push_back({m.T_C_A(r, 0), m.T_C_A(r, 1), m.T_C_A(r, 2), m.T_C_A(r, 3)});
  }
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
  }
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
  const std::string cls = j.value("class", "");
  if (cls == "drawer") {
    m.cls = ArticulationClass::kDrawer;
  } else if (cls == "door") {
    m.cls = ArticulationClass::kDoor;
  } else if (cls == "unknown") {
    m.cls = ArticulationClass::kUnknown;
  } else {
    fail("class", "must be drawer, door or unknown, not '" + cls + "'");
  }
  const auto number = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(field, "must be a finite number");
    return v.get<double>();
  };
  const auto vector3 = [&](const nlohmann::json& v, const std::string& field) {
    if (!v.is_array() || v.size() != 3) fail(field, "must be [x, y, z]");
    return Eigen::Vector3d(number(v[0], field + "[0]"), number(v[1], field + "[1]"),
                           number(v[2], field + "[2]"));
  };
  if (!j.contains("T_C_A") || !j["T_C_A"].is_array() || j["T_C_A"].size() != 4) {
    fail("T_C_A", "must be a 4x4 matrix (4 rows of 4 numbers)");
  }
  for (int r = 0; r < 4; ++r) {
    const auto& row = j["T_C_A"][static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4)
      fail("T_C_A[" + std::to_string(r) + "]", "must have 4 numbers");
    for (int c = 0; c < 4; ++c) {
      m.T_C_A(r, c) = number(row[static_cast<std::size_t>(c)],
                             "T_C_A[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  }
  const Eigen::Matrix3d R = m.T_C_A.block<3, 3>(0, 0);
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0) {
    fail("T_C_A", "its rotation is not orthonormal with determinant +1");
  }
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
  }
  if (j.contains("opening_direction_C")) {
    m.opening_direction_C = vector3(j["opening_direction_C"], "opening_direction_C");
  }
  return m;
}

}  // namespace drawerbench::vision
