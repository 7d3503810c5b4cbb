#include "core/recording/demonstration.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"

namespace drawerbench::recording {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "drawerbench-demonstration";

std::string frame_name(const char* dir, int index) {
  std::ostringstream s;
  s << dir << "/" << std::setw(6) << std::setfill('0') << index << ".png";
  return s.str();
}

void write_png(const fs::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) {
    throw InputError(path.string(), "", "cannot write the image", "check the directory and disk");
  }
}

json array6(const std::array<double, 6>& a) {
  return json(std::vector<double>(a.begin(), a.end()));
}

}  // namespace

DemonstrationWriter::DemonstrationWriter(const fs::path& dir, DemonstrationMeta meta)
    : dir_(dir), meta_(std::move(meta)) {
  if (fs::exists(dir_ / "meta.json")) {
    throw InputError(dir_.string(), "", "already holds a demonstration (meta.json)",
                     "choose another --out directory or remove the old recording");
  }
  std::error_code ec;
  for (const char* sub : {"color", "depth", "labels"}) fs::create_directories(dir_ / sub, ec);
  if (ec) {
    throw InputError(dir_.string(), "", "cannot create the directory: " + ec.message(),
                     "check the path and permissions");
  }
  meta_.frames.clear();
  write_meta();
}

void DemonstrationWriter::add(const Frame& f, double timestamp_s,
                              const std::array<double, 6>& tcp_pose,
                              const std::array<double, 6>& joints) {
  const auto n = static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height);
  if (f.width != meta_.intrinsics.width || f.height != meta_.intrinsics.height ||
      f.rgb.size() != 3 * n || f.depth.size() != n || (!f.labels.empty() && f.labels.size() != n)) {
    throw std::invalid_argument(
        "DemonstrationWriter::add: frame size does not match the intrinsics");
  }
  FrameInfo info;
  info.index = static_cast<int>(meta_.frames.size());
  info.timestamp_s = timestamp_s;
  info.color = frame_name("color", info.index);
  info.depth = frame_name("depth", info.index);
  info.tcp_pose = tcp_pose;
  info.joints = joints;
  cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  write_png(dir_ / info.color, bgr);
  write_png(dir_ / info.depth,
            cv::Mat(f.height, f.width, CV_16UC1, const_cast<std::uint16_t*>(f.depth.data())));
  if (!f.labels.empty()) {
    info.labels = frame_name("labels", info.index);
    write_png(dir_ / info.labels,
              cv::Mat(f.height, f.width, CV_16UC1, const_cast<std::uint16_t*>(f.labels.data())));
  }
  meta_.frames.push_back(info);
  write_meta();
}

void DemonstrationWriter::write_json(const std::string& name, const std::string& text) {
  write_file_atomically(dir_ / name, text);
}

void DemonstrationWriter::write_meta() {
  json frames = json::array();
  for (const auto& f : meta_.frames) {
    json j = {{"index", f.index}, {"timestamp_s", f.timestamp_s},   {"color", f.color},
              {"depth", f.depth}, {"tcp_pose", array6(f.tcp_pose)}, {"joints", array6(f.joints)}};
    if (!f.labels.empty()) j["labels"] = f.labels;
    frames.push_back(j);
  }
  const auto& k = meta_.intrinsics;
  const json meta = {{"format", kFormat},
                     {"version", 1},
                     {"source", meta_.source},
                     {"scenario", meta_.scenario},
                     {"intrinsics",
                      {{"width", k.width},
                       {"height", k.height},
                       {"fx", k.fx},
                       {"fy", k.fy},
                       {"cx", k.cx},
                       {"cy", k.cy}}},
                     {"depth_scale_m", meta_.depth_scale_m},
                     {"depth_aligned_to_color", meta_.depth_aligned_to_color},
                     {"frames", frames}};
  write_file_atomically(dir_ / "meta.json", meta.dump(2) + "\n");
}

DemonstrationMeta read_demonstration_meta(const fs::path& dir) {
  const fs::path path = dir / "meta.json";
  const json doc = read_json_file(path);
  const JsonContext ctx(path.string());
  reject_unknown_members(doc,
                         {"format", "version", "source", "scenario", "intrinsics", "depth_scale_m",
                          "depth_aligned_to_color", "frames"},
                         ctx);
  if (read_string(require_member(doc, "format", ctx), ctx.member("format")) != kFormat) {
    ctx.member("format").fail("not a DrawerBench demonstration",
                              std::string("expected \"") + kFormat + "\"");
  }
  const auto& ver = require_member(doc, "version", ctx);
  if (!ver.is_number_integer() || ver.get<int>() != 1) {
    ctx.member("version").fail("unsupported version " + ver.dump(),
                               "this DrawerBench reads version 1");
  }
  DemonstrationMeta m;
  if (doc.contains("source")) m.source = read_string(doc["source"], ctx.member("source"));
  if (doc.contains("scenario")) m.scenario = read_string(doc["scenario"], ctx.member("scenario"));
  const JsonContext kctx = ctx.member("intrinsics");
  const json& k = require_member(doc, "intrinsics", ctx);
  reject_unknown_members(k, {"width", "height", "fx", "fy", "cx", "cy"}, kctx);
  const auto positive_int = [&](const char* key) {
    const double v = read_finite_number(require_member(k, key, kctx), kctx.member(key));
    if (v < 1 || v > 16384 || v != static_cast<int>(v)) {
      kctx.member(key).fail("expected a whole number of pixels in 1..16384, got " +
                            std::to_string(v));
    }
    return static_cast<int>(v);
  };
  m.intrinsics.width = positive_int("width");
  m.intrinsics.height = positive_int("height");
  for (const auto& [key, out] :
       {std::pair{"fx", &m.intrinsics.fx}, std::pair{"fy", &m.intrinsics.fy},
        std::pair{"cx", &m.intrinsics.cx}, std::pair{"cy", &m.intrinsics.cy}}) {
    *out = read_finite_number(require_member(k, key, kctx), kctx.member(key));
  }
  if (!(m.intrinsics.fx > 0) || !(m.intrinsics.fy > 0)) {
    kctx.member("fx").fail("focal lengths must be positive");
  }
  m.depth_scale_m =
      read_finite_number(require_member(doc, "depth_scale_m", ctx), ctx.member("depth_scale_m"));
  if (!(m.depth_scale_m > 0.0))
    ctx.member("depth_scale_m").fail("must be positive", "the L515 uses 0.00025");
  if (doc.contains("depth_aligned_to_color")) {
    if (!doc["depth_aligned_to_color"].is_boolean()) {
      ctx.member("depth_aligned_to_color").fail("expected true or false");
    }
    m.depth_aligned_to_color = doc["depth_aligned_to_color"].get<bool>();
  }
  const json& frames = require_member(doc, "frames", ctx);
  if (!frames.is_array()) ctx.member("frames").fail("expected an array");
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const JsonContext fctx = ctx.member("frames").element(i);
    const json& f = require_object(frames[i], fctx);
    reject_unknown_members(
        f, {"index", "timestamp_s", "color", "depth", "labels", "tcp_pose", "joints"}, fctx);
    FrameInfo info;
    // Compared as a double first: casting a value outside int's range would be undefined.
    const double index = read_finite_number(require_member(f, "index", fctx), fctx.member("index"));
    if (index != static_cast<double>(i))
      fctx.member("index").fail("frames must be numbered 0, 1, 2, ...");
    info.index = static_cast<int>(i);
    info.timestamp_s =
        read_finite_number(require_member(f, "timestamp_s", fctx), fctx.member("timestamp_s"));
    info.color = read_string(require_member(f, "color", fctx), fctx.member("color"));
    info.depth = read_string(require_member(f, "depth", fctx), fctx.member("depth"));
    if (f.contains("labels")) info.labels = read_string(f["labels"], fctx.member("labels"));
    const auto pose =
        read_finite_array(require_member(f, "tcp_pose", fctx), 6, fctx.member("tcp_pose"));
    const auto q = read_finite_array(require_member(f, "joints", fctx), 6, fctx.member("joints"));
    for (std::size_t j = 0; j < 6; ++j) {
      info.tcp_pose[j] = pose[j];
      info.joints[j] = q[j];
    }
    if (i > 0 && info.timestamp_s < m.frames.back().timestamp_s) {
      fctx.member("timestamp_s").fail("timestamps must not decrease");
    }
    m.frames.push_back(info);
  }
  return m;
}

namespace {

cv::Mat load_image(const fs::path& dir, const DemonstrationMeta& meta, const std::string& rel,
                   int type, int flags) {
  const fs::path path = dir / rel;
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty())
    throw InputError(path.string(), "", "cannot read the image",
                     "check that the recording is complete");
  if (m.cols != meta.intrinsics.width || m.rows != meta.intrinsics.height || m.type() != type) {
    throw InputError(
        path.string(), "",
        "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + " of type " +
            std::to_string(m.type()) + ", expected " + std::to_string(meta.intrinsics.width) + "x" +
            std::to_string(meta.intrinsics.height) + " of type " + std::to_string(type),
        "the images must match meta.json's intrinsics (8-bit colour, 16-bit depth)");
  }
  return m;
}

const FrameInfo& frame_info(const DemonstrationMeta& meta, int index) {
  if (index < 0 || index >= static_cast<int>(meta.frames.size())) {
    throw std::invalid_argument("read_frame: no frame " + std::to_string(index));
  }
  return meta.frames[static_cast<std::size_t>(index)];
}

}  // namespace

std::vector<std::uint16_t> read_depth(const fs::path& dir, const DemonstrationMeta& meta,
                                      int index) {
  const FrameInfo& info = frame_info(meta, index);
  cv::Mat depth = load_image(dir, meta, info.depth, CV_16UC1, cv::IMREAD_UNCHANGED);
  return {depth.ptr<std::uint16_t>(), depth.ptr<std::uint16_t>() + depth.total()};
}

std::vector<std::uint8_t> read_grey(const fs::path& dir, const DemonstrationMeta& meta, int index) {
  const FrameInfo& info = frame_info(meta, index);
  const cv::Mat grey = load_image(dir, meta, info.color, CV_8UC1, cv::IMREAD_GRAYSCALE);
  return {grey.data, grey.data + grey.total()};
}

Frame read_frame(const fs::path& dir, const DemonstrationMeta& meta, int index) {
  const FrameInfo& info = frame_info(meta, index);
  const auto load = [&](const std::string& rel, int type, int flags) {
    return load_image(dir, meta, rel, type, flags);
  };
  Frame f;
  f.width = meta.intrinsics.width;
  f.height = meta.intrinsics.height;
  cv::Mat bgr = load(info.color, CV_8UC3, cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  f.rgb.assign(rgb.data, rgb.data + rgb.total() * 3);
  cv::Mat depth = load(info.depth, CV_16UC1, cv::IMREAD_UNCHANGED);
  f.depth.assign(depth.ptr<std::uint16_t>(), depth.ptr<std::uint16_t>() + depth.total());
  if (!info.labels.empty()) {
    cv::Mat labels = load(info.labels, CV_16UC1, cv::IMREAD_UNCHANGED);
    f.labels.assign(labels.ptr<std::uint16_t>(), labels.ptr<std::uint16_t>() + labels.total());
  }
  return f;
}

}  // namespace drawerbench::recording
