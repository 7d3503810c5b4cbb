// ChArUco board textures from OpenCV's aruco module (kept out of every header).
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "core/sim/render/mesh.hpp"

namespace drawerbench::sim::render {

namespace {

cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary_by_name(const std::string& name) {
  using D = cv::aruco::PREDEFINED_DICTIONARY_NAME;
  static const std::pair<const char*, D> kNames[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  for (const auto& [n, d] : kNames) {
    if (name == n) return d;
  }
  throw std::invalid_argument("unknown aruco dictionary \"" + name +
                              "\" (use e.g. DICT_5X5_100, DICT_4X4_50, DICT_6X6_250)");
}

}  // namespace

std::shared_ptr<const Texture> charuco_texture(int squares_x, int squares_y, double square_m,
                                               double marker_m, const std::string& dictionary,
                                               int pixels_per_square) {
  if (squares_x < 3 || squares_y < 3 || squares_x > 50 || squares_y > 50 || !(square_m > 0) ||
      !(marker_m > 0) || marker_m >= square_m || pixels_per_square < 20 ||
      pixels_per_square > 400) {
    throw std::invalid_argument(
        "charuco board: 3..50 squares each way, 0 < marker < square, 20..400 pixels per square");
  }
  const auto dict = cv::aruco::getPredefinedDictionary(dictionary_by_name(dictionary));
  const auto board = cv::aruco::CharucoBoard::create(
      squares_x, squares_y, static_cast<float>(square_m), static_cast<float>(marker_m), dict);
  cv::Mat img;
  board->draw(cv::Size(squares_x * pixels_per_square, squares_y * pixels_per_square), img, 0, 1);
  auto t = std::make_shared<Texture>();
  t->width = img.cols;
  t->height = img.rows;
  t->rgb.resize(static_cast<std::size_t>(img.total()));
  // OpenCV's image has row 0 at the board's top (+y); texture v = 0 is the -y edge.
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const float g = img.at<std::uint8_t>(img.rows - 1 - y, x) > 127 ? 0.9f : 0.03f;
      t->rgb[static_cast<std::size_t>(y) * static_cast<std::size_t>(img.cols) +
             static_cast<std::size_t>(x)] = Eigen::Vector3f::Constant(g);
    }
  }
  return t;
}

}  // namespace drawerbench::sim::render
