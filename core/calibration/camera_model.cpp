#include "core/calibration/camera_model.hpp"

#include "core/common/json_fields.hpp"

namespace drawerbench::calibration {

Eigen::Vector2d CameraIntrinsics::project(const Eigen::Vector3d& p) const {
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const auto& d = distortion;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {fx * xd + cx, fy * yd + cy};
}

CameraIntrinsics intrinsics_from_json(const nlohmann::json& value, const std::string& source,
                                      const std::string& path) {
  const JsonContext ctx(source, path);
  require_object(value, ctx);
  reject_unknown_members(value, {"width", "height", "fx", "fy", "cx", "cy", "distortion", "source"},
                         ctx);
  CameraIntrinsics k;
  const auto integer = [&](const char* key) {
    const double v = read_finite_number(require_member(value, key, ctx), ctx.member(key));
    if (v != std::floor(v) || v < 16 || v > 16384) {
      ctx.member(key).fail("value " + describe_json_value(value[key]),
                           "give the image size in pixels (16..16384)");
    }
    return static_cast<int>(v);
  };
  k.width = integer("width");
  k.height = integer("height");
  const auto number = [&](const char* key) {
    return read_finite_number(require_member(value, key, ctx), ctx.member(key));
  };
  k.fx = number("fx");
  k.fy = number("fy");
  k.cx = number("cx");
  k.cy = number("cy");
  for (const char* key : {"fx", "fy"}) {
    if (!(number(key) > 0.0)) ctx.member(key).fail("focal length must be > 0 pixels");
  }
  if (k.cx < 0 || k.cx > k.width || k.cy < 0 || k.cy > k.height) {
    ctx.member("cx").fail("principal point (" + std::to_string(k.cx) + ", " + std::to_string(k.cy) +
                              ") outside the " + std::to_string(k.width) + " x " +
                              std::to_string(k.height) + " image",
                          "check that cx, cy belong to this resolution");
  }
  if (value.contains("distortion")) {
    const auto d = read_finite_array(value["distortion"], 5, ctx.member("distortion"));
    for (int i = 0; i < 5; ++i)
      k.distortion[static_cast<std::size_t>(i)] = d[static_cast<std::size_t>(i)];
  }
  if (value.contains("source")) k.source = read_string(value["source"], ctx.member("source"));
  return k;
}

nlohmann::json intrinsics_to_json(const CameraIntrinsics& k) {
  return {{"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"distortion", k.distortion},
          {"source", k.source}};
}

}  // namespace drawerbench::calibration
