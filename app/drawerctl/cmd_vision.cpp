// drawerctl detect / estimate-state / accept-hypothesis: the drawer and door detector on a recorded
// demonstration.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>

#include "cli_args.hpp"
#include "commands.hpp"
#include "core/common/input_error.hpp"
#include "core/geometry/ur_pose.hpp"
#include "core/vision/detector.hpp"
#include "core/vision/model_json.hpp"
#include "core/vision/ply_export.hpp"

namespace drawerbench::cli {
namespace {

namespace fs = std::filesystem;

struct DetectOptions {
  std::string demo;
  std::string out;
  std::string export_ply;
  std::string camera_mount;  // x,y,z,rx,ry,rz: T_T_C from the hand-eye calibration
  bool json = false;
};

// "Up" in the camera frame from the first frame's capture pose and the camera mount.
std::optional<Eigen::Vector3d> up_from_mount(const vision::DepthSequence& seq,
                                             const std::string& mount) {
  if (mount.empty()) return std::nullopt;
  const auto m = parse_array<6>(mount, "--camera-mount", "-0.0601,0.0601,0.06,0,0,-2.356");
  const Eigen::Isometry3d T_B_T =
      geometry::to_isometry(geometry::UrPose::from_array(seq.tcp_poses.front()));
  const Eigen::Isometry3d T_T_C = geometry::to_isometry(geometry::UrPose::from_array(m));
  return (T_B_T * T_T_C).rotation().transpose() * Eigen::Vector3d::UnitZ();
}

void write_file_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) {
      throw InputError(path.string(), "", "cannot be written", "check the directory exists");
    }
    out << text;
    if (!out) throw InputError(path.string(), "", "writing failed", "check the free disk space");
  }
  fs::rename(tmp, path);
}

int run_detect(const DetectOptions& o) {
  const vision::DepthSequence seq = vision::load_depth_sequence(o.demo);
  vision::DetectorOptions dopt;
  dopt.up_in_camera = up_from_mount(seq, o.camera_mount);
  const vision::DetectionResult model = vision::detect(seq, dopt);
  const nlohmann::json j = vision::model_to_json(model);
  if (!o.out.empty()) write_file_atomically(o.out, j.dump(2) + "\n");
  if (!o.export_ply.empty()) vision::export_ply(o.demo, o.export_ply, &model);
  if (o.json) {
    print_json(j);
  } else {
    std::cout << vision::to_string(model.cls) << " (confidence " << std::fixed
              << std::setprecision(2) << model.confidence << "): " << model.reason << "\n";
    if (model.cls != vision::ArticulationClass::kUnknown) {
      const Eigen::Vector3d c = model.T_C_A.block<3, 1>(0, 3);
      std::cout << std::setprecision(4) << "  front centre (camera) " << c.transpose() << " m, "
                << "width " << model.width_m << " m, height " << model.height_m << " m\n"
                << "  opening direction " << model.opening_direction_C.transpose() << "\n";
      if (model.handle_C) std::cout << "  handle " << model.handle_C->transpose() << " m\n";
      const auto& st =
          model.cls == vision::ArticulationClass::kDrawer ? model.states_m : model.states_rad;
      if (!st.empty()) {
        std::cout << "  largest opening " << *std::max_element(st.begin(), st.end())
                  << (model.cls == vision::ArticulationClass::kDrawer ? " m" : " rad") << "\n";
      }
    }
    for (std::size_t i = 0; i < model.hypotheses.size(); ++i) {
      const auto& h = model.hypotheses[i];
      std::cout << "  hypothesis " << i << ": " << vision::to_string(h.cls) << " score "
                << std::setprecision(2) << h.score << ": " << h.verdict << "\n";
    }
  }
  return model.cls == vision::ArticulationClass::kUnknown ? 3 : 0;
}

struct EstimateOptions {
  std::string model;
  std::string demo;
  int frame = 0;
  bool json = false;
};

int run_estimate(const EstimateOptions& o) {
  const vision::DetectionResult model = vision::read_model(o.model);
  const vision::DepthSequence seq = vision::load_depth_sequence(o.demo);
  if (o.frame < 0 || o.frame >= static_cast<int>(seq.depth_m.size())) {
    throw InputError("--frame", "",
                     "frame " + std::to_string(o.frame) + " is not in the demonstration",
                     "give 0.." + std::to_string(seq.depth_m.size() - 1));
  }
  const vision::StateEstimate e = vision::estimate_state(model, seq, o.frame);
  const bool door = model.cls == vision::ArticulationClass::kDoor;
  if (o.json) {
    nlohmann::json j = {{"valid", e.valid},
                        {"confidence", e.confidence},
                        {"support_points", e.support_points},
                        {"reason", e.reason}};
    j[door ? "state_rad" : "state_m"] = e.valid ? nlohmann::json(e.state) : nlohmann::json(nullptr);
    print_json(j);
  } else if (e.valid) {
    std::cout << (door ? "door angle " : "drawer opening ") << std::fixed << std::setprecision(4)
              << e.state << (door ? " rad" : " m") << " (confidence " << std::setprecision(2)
              << e.confidence << ", " << e.support_points << " points)\n";
  } else {
    std::cout << "no estimate: " << e.reason << "\n";
  }
  return e.valid ? 0 : 3;
}

struct AcceptOptions {
  std::string model;
  int index = -1;
  std::string out;
  bool json = false;
};

// The operator's choice over the detector's: hypothesis K of a model file becomes the model.
int run_accept(const AcceptOptions& o) {
  const vision::DetectionResult detection = vision::read_model(o.model);
  vision::DetectionResult accepted;
  try {
    accepted = vision::accept_hypothesis(detection, o.index);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.model, "hypotheses", e.what(),
                     "pick a drawer or door hypothesis listed by `drawerctl detect` (a model "
                     "written before hypotheses carried their models needs detecting again)");
  }
  const nlohmann::json j = vision::model_to_json(accepted);
  write_file_atomically(o.out.empty() ? fs::path(o.model) : fs::path(o.out), j.dump(2) + "\n");
  if (o.json) {
    print_json(j);
  } else {
    std::cout << "accepted hypothesis " << o.index << ": " << vision::to_string(accepted.cls)
              << std::fixed << std::setprecision(3) << ", " << accepted.width_m << " x "
              << accepted.height_m << " m, written to " << (o.out.empty() ? o.model : o.out)
              << "\n";
  }
  return 0;
}

}  // namespace

void add_vision_commands(CLI::App& app, int& exit_code) {
  auto d = std::make_shared<DetectOptions>();
  auto* det = app.add_subcommand(
      "detect", "detect the drawer or door a person opened in a demonstration (exit 3: unknown)");
  det->add_option("demo", d->demo, "demonstration directory (docs/formats.md)")->required();
  det->add_option("--out", d->out, "write the model JSON here");
  det->add_option("--export-ply", d->export_ply,
                  "write every frame as PLY into this new directory");
  det->add_option("--camera-mount", d->camera_mount,
                  "T_T_C as x,y,z,rx,ry,rz (hand-eye calibration): tells the detector where up "
                  "is; default: the image's up");
  det->add_flag("--json", d->json, "print the model as JSON");
  det->callback([d, &exit_code] { exit_code = run_detect(*d); });

  auto e = std::make_shared<EstimateOptions>();
  auto* est = app.add_subcommand("estimate-state",
                                 "the opening of a detected drawer (or door angle) in one frame");
  est->add_option("--model", e->model, "model JSON from `drawerctl detect --out`")->required();
  est->add_option("--demo", e->demo, "demonstration directory")->required();
  est->add_option("--frame", e->frame, "frame index")->required();
  est->add_flag("--json", e->json, "print JSON");
  est->callback([e, &exit_code] { exit_code = run_estimate(*e); });

  auto a = std::make_shared<AcceptOptions>();
  auto* acc = app.add_subcommand(
      "accept-hypothesis",
      "make one of a model's hypotheses the model, in place of the detector's choice");
  acc->add_option("--model", a->model, "model JSON from `drawerctl detect --out`")->required();
  acc->add_option("--index", a->index, "the hypothesis, as `drawerctl detect` lists them from 0")
      ->required();
  acc->add_option("--out", a->out, "write the accepted model here (default: over --model)");
  acc->add_flag("--json", a->json, "print the accepted model as JSON");
  acc->callback([a, &exit_code] { exit_code = run_accept(*a); });
}

}  // namespace drawerbench::cli
