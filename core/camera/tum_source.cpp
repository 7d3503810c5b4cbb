#include "core/camera/tum_source.hpp"

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "core/camera/association.hpp"
#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"

namespace drawerbench::camera {

namespace fs = std::filesystem;

namespace {

// TUM's depth PNGs: 5000 units per metre (a value of 5000 is 1 m).
constexpr double kTumDepthScaleM = 1.0 / 5000.0;

const char* kLayoutFix =
    "a TUM RGB-D sequence is a directory with rgb.txt, depth.txt, rgb/ and depth/ (extract the "
    "sequence's .tgz as it comes)";

struct ListEntry {
  double timestamp_s;
  std::string file;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

double parse_timestamp(const std::string& text, const fs::path& file, int line) {
  std::size_t used = 0;
  double t = 0;
  try {
    t = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(t)) {
    throw InputError(file.string(), "line " + std::to_string(line),
                     "'" + text + "' is not a timestamp",
                     "lines are 'timestamp filename' with the timestamp in seconds");
  }
  return t;
}

// rgb.txt / depth.txt: "timestamp filename" per line, '#' comments; sorted by time here, since
// playback and the association both need time order.
std::vector<ListEntry> read_list(const fs::path& file) {
  std::ifstream in(file);
  if (!in) {
    throw InputError(file.string(), "", "is missing or unreadable", kLayoutFix);
  }
  std::vector<ListEntry> entries;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string text = trim(raw);
    if (text.empty() || text[0] == '#') continue;
    std::istringstream fields(text);
    std::string stamp, name, extra;
    fields >> stamp >> name;
    if (name.empty() || (fields >> extra)) {
      throw InputError(file.string(), "line " + std::to_string(line),
                       "expected 'timestamp filename', got '" + text + "'",
                       "fix or remove the line");
    }
    entries.push_back({parse_timestamp(stamp, file, line), name});
  }
  std::stable_sort(entries.begin(), entries.end(), [](const ListEntry& a, const ListEntry& b) {
    return a.timestamp_s < b.timestamp_s;
  });
  return entries;
}

std::vector<TumSource::Pair> read_associations(const fs::path& file) {
  std::ifstream in(file);
  if (!in) {
    throw InputError(file.string(), "", "is missing or unreadable",
                     "give an associations file written by TUM's associate.py, or none to pair "
                     "rgb.txt with depth.txt by timestamp");
  }
  std::vector<TumSource::Pair> pairs;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string text = trim(raw);
    if (text.empty() || text[0] == '#') continue;
    std::istringstream fields(text);
    std::string t1, f1, t2, f2, extra;
    fields >> t1 >> f1 >> t2 >> f2;
    if (f2.empty() || (fields >> extra)) {
      throw InputError(file.string(), "line " + std::to_string(line),
                       "expected 'timestamp file timestamp file', got '" + text + "'",
                       "fix or remove the line");
    }
    const double s1 = parse_timestamp(t1, file, line);
    const double s2 = parse_timestamp(t2, file, line);
    // associate.py writes its first argument first; people call it either way round, so the
    // depth image is the one under depth/.
    const bool first_is_depth = f1.rfind("depth", 0) == 0;
    const bool second_is_depth = f2.rfind("depth", 0) == 0;
    if (first_is_depth == second_is_depth) {
      throw InputError(file.string(), "line " + std::to_string(line),
                       "cannot tell the depth image from the colour image in '" + text + "'",
                       "one file must be under depth/ and the other under rgb/");
    }
    if (first_is_depth) {
      pairs.push_back({s2, f2, f1});
    } else {
      pairs.push_back({s1, f1, f2});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(),
                   [](const auto& a, const auto& b) { return a.timestamp_s < b.timestamp_s; });
  return pairs;
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace

recording::CameraIntrinsics tum_intrinsics(const std::string& camera) {
  recording::CameraIntrinsics k;  // 640x480
  if (camera == "fr1") {
    k.fx = 517.3, k.fy = 516.5, k.cx = 318.6, k.cy = 255.3;
  } else if (camera == "fr2") {
    k.fx = 520.9, k.fy = 521.0, k.cx = 325.1, k.cy = 249.7;
  } else if (camera == "fr3") {
    k.fx = 535.4, k.fy = 539.2, k.cx = 320.1, k.cy = 247.6;
  } else if (camera == "ros") {
    k.fx = 525.0, k.fy = 525.0, k.cx = 319.5, k.cy = 239.5;
  } else {
    throw InputError("camera", "", "unknown TUM camera '" + camera + "'",
                     "use fr1, fr2, fr3 or ros, or give an intrinsics file");
  }
  return k;
}

recording::CameraIntrinsics read_intrinsics_file(const fs::path& path) {
  const nlohmann::json doc = read_json_file(path);
  JsonContext ctx(path.string());
  require_object(doc, ctx);
  const nlohmann::json* k = &doc;
  for (const char* key : {"intrinsics", "camera"}) {
    if (doc.contains(key)) {
      ctx = ctx.member(key);
      k = &require_object(doc[key], ctx);
      break;
    }
  }
  recording::CameraIntrinsics out;
  const auto pixels = [&](const char* key) {
    const double v = read_finite_number(require_member(*k, key, ctx), ctx.member(key));
    if (v < 1 || v > 16384 || v != std::floor(v)) {
      ctx.member(key).fail("expected a whole number of pixels in 1..16384");
    }
    return static_cast<int>(v);
  };
  out.width = pixels("width");
  out.height = pixels("height");
  out.fx = read_finite_number(require_member(*k, "fx", ctx), ctx.member("fx"));
  out.fy = read_finite_number(require_member(*k, "fy", ctx), ctx.member("fy"));
  out.cx = read_finite_number(require_member(*k, "cx", ctx), ctx.member("cx"));
  out.cy = read_finite_number(require_member(*k, "cy", ctx), ctx.member("cy"));
  if (!(out.fx > 0)) ctx.member("fx").fail("focal lengths must be positive");
  if (!(out.fy > 0)) ctx.member("fy").fail("focal lengths must be positive");
  return out;
}

TumSource::TumSource(fs::path dir, TumOptions options)
    : dir_(std::move(dir)), options_(std::move(options)) {}

std::string TumSource::name() const { return "TUM RGB-D " + dir_.string(); }

void TumSource::open() {
  if (opened_) return;
  if (!(options_.tolerance_s >= 0.0) || !std::isfinite(options_.tolerance_s)) {
    throw InputError(name(), "tolerance_s", "must be a finite number of seconds >= 0",
                     "TUM's associate.py uses 0.02");
  }
  if (!fs::is_directory(dir_)) {
    throw InputError(dir_.string(), "", "is not a directory", kLayoutFix);
  }
  if (!options_.intrinsics_file.empty()) {
    intrinsics_ = read_intrinsics_file(options_.intrinsics_file);
  } else if (!options_.camera.empty()) {
    intrinsics_ = tum_intrinsics(options_.camera);
  } else {
    // TUM's sequences are named rgbd_dataset_freiburgN_...; N is the camera.
    static const std::regex freiburg("freiburg([123])");
    std::smatch m;
    fs::path normal = fs::absolute(dir_).lexically_normal();
    if (normal.filename().empty()) normal = normal.parent_path();  // "dir/" ends in ""
    const std::string dir_name = normal.filename().string();
    if (!std::regex_search(dir_name, m, freiburg)) {
      throw InputError(dir_.string(), "intrinsics",
                       "no intrinsics given and the directory name does not say which TUM camera",
                       "name the camera (fr1, fr2, fr3 or ros) or give an intrinsics JSON file");
    }
    intrinsics_ = tum_intrinsics("fr" + m[1].str());
  }

  if (!options_.associations.empty()) {
    // A bare name ("associations.txt") is looked for inside the sequence first.
    fs::path file = options_.associations;
    if (file.is_relative() && fs::exists(dir_ / file)) file = dir_ / file;
    pairs_ = read_associations(file);
  } else {
    const auto rgb = read_list(dir_ / "rgb.txt");
    const auto depth = read_list(dir_ / "depth.txt");
    std::vector<double> ta, tb;
    for (const auto& e : rgb) ta.push_back(e.timestamp_s);
    for (const auto& e : depth) tb.push_back(e.timestamp_s);
    const auto matched = associate_by_timestamp(ta, tb, options_.tolerance_s);
    if (matched.empty()) {
      const double gap = closest_gap_s(ta, tb);
      throw InputError(
          (dir_ / "rgb.txt").string(), "",
          rgb.empty() || depth.empty()
              ? std::string(rgb.empty() ? "rgb.txt" : "depth.txt") + " lists no images"
              : "no colour image has a depth image within " + std::to_string(options_.tolerance_s) +
                    " s (the closest pair is " + std::to_string(gap) + " s apart)",
          rgb.empty() || depth.empty() ? std::string(kLayoutFix)
                                       : "check that rgb.txt and depth.txt belong to the same "
                                         "sequence, or raise the association tolerance");
    }
    pairs_.clear();
    for (const auto& [i, j] : matched) {
      pairs_.push_back({rgb[i].timestamp_s, rgb[i].file, depth[j].file});
    }
  }
  if (pairs_.empty()) {
    throw InputError(options_.associations.string(), "", "lists no image pairs",
                     "write the associations with TUM's associate.py");
  }
  opened_ = true;
  next_ = 0;
}

std::optional<std::size_t> TumSource::frames() const {
  if (!opened_) return std::nullopt;
  return pairs_.size();
}

std::optional<CameraFrame> TumSource::next() {
  open();
  if (next_ >= pairs_.size()) return std::nullopt;
  const Pair& p = pairs_[next_];
  const fs::path color_path = dir_ / p.color;
  const fs::path depth_path = dir_ / p.depth;
  const cv::Mat bgr = cv::imread(color_path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) {
    throw InputError(color_path.string(), "", "cannot read the colour image",
                     "check that the sequence is complete (rgb.txt lists it)");
  }
  const cv::Mat depth = cv::imread(depth_path.string(), cv::IMREAD_UNCHANGED);
  if (depth.empty()) {
    throw InputError(depth_path.string(), "", "cannot read the depth image",
                     "check that the sequence is complete (depth.txt lists it)");
  }
  if (depth.type() != CV_16UC1) {
    throw InputError(depth_path.string(), "",
                     "depth must be a 16-bit single-channel PNG, this one has " +
                         std::to_string(depth.channels()) + " channel(s) of " +
                         std::to_string(8 * depth.elemSize1()) + " bits",
                     "use TUM's depth/ images as they come (16-bit, 5000 per metre)");
  }
  if (bgr.size() != depth.size()) {
    throw InputError(depth_path.string(), "",
                     "depth is " + size_text(depth.cols, depth.rows) + " but its colour image " +
                         color_path.string() + " is " + size_text(bgr.cols, bgr.rows),
                     "colour and depth must be registered images of one size");
  }
  if (bgr.cols != intrinsics_.width || bgr.rows != intrinsics_.height) {
    throw InputError(color_path.string(), "",
                     "the image is " + size_text(bgr.cols, bgr.rows) +
                         " but the intrinsics are for " +
                         size_text(intrinsics_.width, intrinsics_.height),
                     "give intrinsics for this image size");
  }
  CameraFrame f;
  f.intrinsics = intrinsics_;
  f.depth_scale_m = kTumDepthScaleM;
  f.timestamp_s = p.timestamp_s;
  f.image.width = bgr.cols;
  f.image.height = bgr.rows;
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  f.image.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  f.image.depth.assign(depth.ptr<std::uint16_t>(), depth.ptr<std::uint16_t>() + depth.total());
  ++next_;
  return f;
}

}  // namespace drawerbench::camera
