#include "core/camera/ros_conversion.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "core/common/input_error.hpp"

namespace drawerbench::camera::ros_detail {

namespace {

std::string size_text(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// The bytes of one image are its rows at `step` apart; a message whose data is shorter (a
// truncated or hand-made message) would be read past its end.
void check_layout(const sensor_msgs::Image& image, std::size_t bytes_per_pixel,
                  const std::string& source, const std::string& topic) {
  if (image.width == 0 || image.height == 0 || image.width > 16384 || image.height > 16384) {
    throw InputError(source, topic + ".width",
                     "image size " + size_text(image.width, image.height) + " is not usable",
                     "record a camera stream with a real image size");
  }
  const std::size_t row = static_cast<std::size_t>(image.width) * bytes_per_pixel;
  if (image.step < row) {
    throw InputError(source, topic + ".step",
                     "row stride " + std::to_string(image.step) + " is shorter than a row of " +
                         std::to_string(row) + " bytes",
                     "the message is corrupt; re-record it");
  }
  if (image.data.size() < static_cast<std::size_t>(image.step) * image.height) {
    throw InputError(source, topic + ".data",
                     "holds " + std::to_string(image.data.size()) + " bytes, " +
                         size_text(image.width, image.height) + " at stride " +
                         std::to_string(image.step) + " needs " +
                         std::to_string(static_cast<std::size_t>(image.step) * image.height),
                     "the message is truncated; re-record it");
  }
}

// RGB8 of a checked rgb8/bgr8 image into f.image (width, height, rgb).
void fill_rgb(const sensor_msgs::Image& color, CameraFrame& f) {
  const std::size_t w = color.width, h = color.height;
  f.image.width = static_cast<int>(w);
  f.image.height = static_cast<int>(h);
  f.image.rgb.resize(w * h * 3);
  const bool bgr = color.encoding == "bgr8";
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t* in = color.data.data() + y * color.step;
    std::uint8_t* out = f.image.rgb.data() + y * w * 3;
    if (!bgr) {
      std::memcpy(out, in, w * 3);
      continue;
    }
    for (std::size_t x = 0; x < w; ++x) {
      out[3 * x + 0] = in[3 * x + 2];
      out[3 * x + 1] = in[3 * x + 1];
      out[3 * x + 2] = in[3 * x + 0];
    }
  }
}

// A checked depth image as 16-bit units; `scale` gets metres per unit.
std::vector<std::uint16_t> decode_depth(const sensor_msgs::Image& depth, const DepthUnits& units,
                                        double& scale) {
  const std::size_t w = depth.width, h = depth.height;
  std::vector<std::uint16_t> out(w * h);
  // Messages say their byte order; every machine we build for is little-endian.
  const bool swap = depth.is_bigendian != 0;
  if (depth.encoding != "32FC1") {
    scale = units.depth_scale_m;
    for (std::size_t y = 0; y < h; ++y) {
      const std::uint8_t* in = depth.data.data() + y * depth.step;
      for (std::size_t x = 0; x < w; ++x) {
        std::uint16_t v;
        std::memcpy(&v, in + 2 * x, 2);
        if (swap) v = static_cast<std::uint16_t>((v >> 8) | (v << 8));
        out[y * w + x] = v;
      }
    }
    return out;
  }
  scale = units.float_depth_scale_m;
  const double max_units = 65535.0;
  for (std::size_t y = 0; y < h; ++y) {
    const std::uint8_t* in = depth.data.data() + y * depth.step;
    for (std::size_t x = 0; x < w; ++x) {
      std::uint32_t bits;
      std::memcpy(&bits, in + 4 * x, 4);
      if (swap) bits = __builtin_bswap32(bits);
      float metres;
      std::memcpy(&metres, &bits, 4);
      // NaN (no return) and depths beyond what 16 bits hold at this scale become "none".
      const double u = std::round(static_cast<double>(metres) / units.float_depth_scale_m);
      out[y * w + x] =
          (std::isfinite(u) && u > 0 && u <= max_units) ? static_cast<std::uint16_t>(u) : 0;
    }
  }
  return out;
}

// An image whose size is not its camera_info's.
void check_size(const sensor_msgs::Image& image, const recording::CameraIntrinsics& k,
                const std::string& source, const std::string& topic, const std::string& info) {
  if (static_cast<int>(image.width) != k.width || static_cast<int>(image.height) != k.height) {
    throw InputError(
        source, topic,
        "images are " + size_text(image.width, image.height) + " but camera_info" +
            (info.empty() ? "" : " (" + info + ")") + " is for " +
            size_text(static_cast<std::uint32_t>(k.width), static_cast<std::uint32_t>(k.height)),
        "record the camera_info of the same stream as the images");
  }
}

}  // namespace

double stamp_s(const std_msgs::Header& header, double fallback_s) {
  if (header.stamp.isZero()) return fallback_s;
  return header.stamp.toSec();
}

void check_color_encoding(const sensor_msgs::Image& image, const std::string& source,
                          const std::string& topic) {
  if (image.encoding != "rgb8" && image.encoding != "bgr8") {
    throw InputError(source, topic + ".encoding",
                     "colour images must be rgb8 or bgr8, this stream is '" + image.encoding + "'",
                     "record the camera's colour image_raw topic (not a mono, Bayer or "
                     "compressed stream)");
  }
}

void check_depth_encoding(const sensor_msgs::Image& image, const std::string& source,
                          const std::string& topic) {
  if (image.encoding != "16UC1" && image.encoding != "mono16" && image.encoding != "32FC1") {
    throw InputError(source, topic + ".encoding",
                     "depth images must be 16UC1, mono16 (RealSense recordings) or 32FC1, this "
                     "stream is '" +
                         image.encoding + "'",
                     "record the depth image_raw topic (aligned_depth_to_color), not a colourised "
                     "or compressed depth stream");
  }
}

recording::CameraIntrinsics intrinsics_from(const sensor_msgs::CameraInfo& info,
                                            const std::string& source, const std::string& topic) {
  recording::CameraIntrinsics k;
  k.width = static_cast<int>(info.width);
  k.height = static_cast<int>(info.height);
  // K is row-major [fx 0 cx; 0 fy cy; 0 0 1].
  k.fx = info.K[0];
  k.fy = info.K[4];
  k.cx = info.K[2];
  k.cy = info.K[5];
  if (info.width == 0 || info.height == 0 || info.width > 16384 || info.height > 16384) {
    throw InputError(
        source, topic + ".width",
        "camera_info's image size " + size_text(info.width, info.height) + " is not usable",
        "publish the camera's calibrated camera_info");
  }
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) &&
        std::isfinite(k.cy))) {
    throw InputError(source, topic + ".K",
                     "camera_info has no usable focal lengths (K = [" + std::to_string(k.fx) +
                         ", ..., " + std::to_string(k.fy) + ", ...])",
                     "the camera is uncalibrated: publish its calibrated camera_info");
  }
  return k;
}

CameraFrame make_frame(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                       const recording::CameraIntrinsics& intrinsics, const DepthUnits& units,
                       const std::string& source, const std::string& color_topic,
                       const std::string& depth_topic) {
  check_color_encoding(color, source, color_topic);
  check_depth_encoding(depth, source, depth_topic);
  check_layout(color, 3, source, color_topic);
  const bool float_depth = depth.encoding == "32FC1";
  check_layout(depth, float_depth ? 4 : 2, source, depth_topic);
  if (color.width != depth.width || color.height != depth.height) {
    throw InputError(source, depth_topic,
                     "depth is " + size_text(depth.width, depth.height) + " but colour (" +
                         color_topic + ") is " + size_text(color.width, color.height),
                     "use depth aligned to colour (realsense2_camera with align_depth:=true, "
                     "topic aligned_depth_to_color/image_raw)");
  }
  if (static_cast<int>(color.width) != intrinsics.width ||
      static_cast<int>(color.height) != intrinsics.height) {
    throw InputError(source, color_topic,
                     "images are " + size_text(color.width, color.height) +
                         " but camera_info is for " +
                         size_text(static_cast<std::uint32_t>(intrinsics.width),
                                   static_cast<std::uint32_t>(intrinsics.height)),
                     "record the camera_info of the same stream as the images");
  }
  CameraFrame f;
  f.intrinsics = intrinsics;
  fill_rgb(color, f);
  f.image.depth = decode_depth(depth, units, f.depth_scale_m);
  return f;
}

sensor_msgs::Image decompress(const sensor_msgs::CompressedImage& image, bool depth,
                              const std::string& source, const std::string& topic) {
  const std::string& fmt = image.format;
  const auto fail = [&](const std::string& what) {
    return InputError(source, topic + ".format", "compressed image (format '" + fmt + "') " + what,
                      depth ? "record the depth image_raw/compressedDepth stream (16UC1 PNG), or "
                              "image_raw itself"
                            : "record the colour image_raw/compressed stream (jpeg or png), or "
                              "image_raw itself");
  };
  sensor_msgs::Image out;
  out.header = image.header;
  out.is_bigendian = 0;
  const bool compressed_depth = fmt.find("compressedDepth") != std::string::npos;
  if (depth != compressed_depth && depth && fmt.find("png") == std::string::npos) {
    throw fail("is not a depth stream");
  }
  if (!depth && compressed_depth) throw fail("is a depth stream, not a colour one");
  // compressedDepth: a 12-byte header (format, two quantisation parameters), then the PNG.
  std::size_t offset = 0;
  float quant_a = 0.0F, quant_b = 0.0F;
  if (compressed_depth) {
    if (image.data.size() < 12) throw fail("is shorter than its 12-byte header");
    std::memcpy(&quant_a, image.data.data() + 4, 4);
    std::memcpy(&quant_b, image.data.data() + 8, 4);
    offset = 12;
  }
  if (image.data.size() <= offset) throw fail("is empty");
  const cv::Mat bytes(1, static_cast<int>(image.data.size() - offset), CV_8UC1,
                      const_cast<std::uint8_t*>(image.data.data() + offset));
  cv::Mat m;
  try {
    m = cv::imdecode(bytes, depth ? cv::IMREAD_UNCHANGED : cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    m = cv::Mat();
  }
  if (m.empty()) throw fail("does not decode");
  out.width = static_cast<std::uint32_t>(m.cols);
  out.height = static_cast<std::uint32_t>(m.rows);
  const auto copy_rows = [&](const char* encoding, std::uint32_t bytes_per_pixel) {
    out.encoding = encoding;
    out.step = bytes_per_pixel * out.width;
    out.data.resize(static_cast<std::size_t>(out.step) * out.height);
    for (int y = 0; y < m.rows; ++y) {
      std::memcpy(out.data.data() + static_cast<std::size_t>(y) * out.step, m.ptr(y), out.step);
    }
    return out;
  };
  if (!depth) return copy_rows("bgr8", 3);
  if (m.type() != CV_16UC1) throw fail("is not a 16-bit single-channel image");
  if (fmt.rfind("32FC1", 0) != 0) return copy_rows("16UC1", 2);
  // 32FC1 compressedDepth: 16-bit inverse depth, depth = a / (v - b); 0 = no depth.
  if (!(std::isfinite(quant_a) && std::isfinite(quant_b) && quant_a > 0)) {
    throw fail("has no usable depth quantisation in its header");
  }
  out.encoding = "32FC1";
  out.step = 4 * out.width;
  out.data.resize(static_cast<std::size_t>(out.step) * out.height);
  for (int y = 0; y < m.rows; ++y) {
    const auto* in = m.ptr<std::uint16_t>(y);
    for (int x = 0; x < m.cols; ++x) {
      float metres = std::numeric_limits<float>::quiet_NaN();
      if (in[x] != 0 && static_cast<float>(in[x]) > quant_b) {
        metres = quant_a / (static_cast<float>(in[x]) - quant_b);
      }
      std::memcpy(out.data.data() + static_cast<std::size_t>(y) * out.step + 4 * x, &metres, 4);
    }
  }
  return out;
}

CameraFrame make_registered_frame(const sensor_msgs::Image& color, const sensor_msgs::Image& depth,
                                  const Registration& registration, const DepthUnits& units,
                                  const std::string& source, const std::string& color_topic,
                                  const std::string& depth_topic) {
  check_color_encoding(color, source, color_topic);
  check_depth_encoding(depth, source, depth_topic);
  check_layout(color, 3, source, color_topic);
  check_layout(depth, depth.encoding == "32FC1" ? 4 : 2, source, depth_topic);
  check_size(color, registration.color, source, color_topic, registration.color_info_topic);
  check_size(depth, registration.depth, source, depth_topic, "");
  CameraFrame f;
  f.intrinsics = registration.color;
  fill_rgb(color, f);
  const std::vector<std::uint16_t> raw = decode_depth(depth, units, f.depth_scale_m);
  f.image.depth = register_depth(raw, registration.depth, registration.color_from_depth,
                                 registration.color, f.depth_scale_m);
  f.depth_aligned_to_color = true;
  return f;
}

}  // namespace drawerbench::camera::ros_detail
