// Calibration boards: configuration, corner layout, and printable files at true scale.
#include "core/calibration/board.hpp"

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/calibration/board_internal.hpp"
#include "core/common/file_io.hpp"
#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"

namespace drawerbench::calibration {

namespace {

struct DictionaryName {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
  int markers;
};
constexpr DictionaryName kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50, 50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100, 100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250, 250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000, 1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50, 50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100, 100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250, 250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000, 1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50, 50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100, 100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250, 250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000, 1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50, 50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100, 100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250, 250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000, 1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL, 1024},
};

const DictionaryName* find_dictionary(const std::string& name) {
  for (const auto& d : kDictionaries) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

std::string dictionary_list() {
  std::string s;
  for (const auto& d : kDictionaries) s += (s.empty() ? "" : ", ") + std::string(d.name);
  return s;
}

void put_be32(std::string& s, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) s.push_back(static_cast<char>((v >> shift) & 0xff));
}

std::string deflate(const std::vector<std::uint8_t>& data) {
  uLongf size = compressBound(static_cast<uLong>(data.size()));
  std::string out(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(out.data()), &size, data.data(),
                static_cast<uLong>(data.size()), 9) != Z_OK) {
    throw std::runtime_error("zlib compression of the board image failed");
  }
  out.resize(size);
  return out;
}

// Whole pixels per square so that every square edge falls on a pixel edge.
int pixels_per_square(const BoardConfig& b, double dots_per_inch) {
  return std::max(8, static_cast<int>(std::lround(b.square_m / 0.0254 * dots_per_inch)));
}

std::string type_name(BoardConfig::Type t) {
  return t == BoardConfig::Type::kCharuco ? "charuco" : "chessboard";
}

std::string describe(const BoardConfig& b) {
  std::ostringstream s;
  s << (b.type == BoardConfig::Type::kCharuco ? "ChArUco " : "Chessboard ") << b.squares_x << " x "
    << b.squares_y << " squares of " << b.square_m * 1000.0 << " mm";
  if (b.type == BoardConfig::Type::kCharuco) {
    s << ", markers " << b.marker_m * 1000.0 << " mm, " << b.dictionary;
  }
  return s.str();
}

}  // namespace

namespace detail {

cv::Ptr<cv::aruco::CharucoBoard> opencv_charuco_board(const BoardConfig& board) {
  const DictionaryName* d = find_dictionary(board.dictionary);
  if (d == nullptr) throw std::invalid_argument("unknown dictionary " + board.dictionary);
  return cv::aruco::CharucoBoard::create(
      board.squares_x, board.squares_y, static_cast<float>(board.square_m),
      static_cast<float>(board.marker_m), cv::aruco::getPredefinedDictionary(d->id));
}

}  // namespace detail

void validate_board(const BoardConfig& b, const std::string& source) {
  if (b.squares_x < 3 || b.squares_x > 50) {
    throw InputError(source, "squares[0]", "value " + std::to_string(b.squares_x),
                     "a board has 3..50 squares each way");
  }
  if (b.squares_y < 3 || b.squares_y > 50) {
    throw InputError(source, "squares[1]", "value " + std::to_string(b.squares_y),
                     "a board has 3..50 squares each way");
  }
  if (!(std::isfinite(b.square_m) && b.square_m >= 0.002 && b.square_m <= 0.5)) {
    throw InputError(source, "square_m", "value " + std::to_string(b.square_m),
                     "give the printed square size in metres (0.002..0.5), e.g. 0.035");
  }
  if (b.type == BoardConfig::Type::kChessboard) {
    if (b.squares_x % 2 == b.squares_y % 2) {
      throw InputError(source, "squares",
                       "a chessboard of " + std::to_string(b.squares_x) + " x " +
                           std::to_string(b.squares_y) + " looks the same turned by 180 degrees",
                       "use one odd and one even count (e.g. 9 x 6), or a ChArUco board");
    }
    return;
  }
  if (!(std::isfinite(b.marker_m) && b.marker_m > 0.0 && b.marker_m < b.square_m)) {
    throw InputError(source, "marker_m", "value " + std::to_string(b.marker_m),
                     "the marker must be smaller than the square (typically 0.75 of it)");
  }
  const DictionaryName* d = find_dictionary(b.dictionary);
  if (d == nullptr) {
    throw InputError(source, "dictionary", "unknown dictionary \"" + b.dictionary + "\"",
                     "use one of " + dictionary_list());
  }
  const int markers = (b.squares_x * b.squares_y) / 2;
  if (markers > d->markers) {
    throw InputError(source, "dictionary",
                     b.dictionary + " has " + std::to_string(d->markers) +
                         " markers, the board needs " + std::to_string(markers),
                     "use a larger dictionary (e.g. DICT_5X5_250) or fewer squares");
  }
}

BoardConfig board_from_json(const nlohmann::json& value, const std::string& source) {
  const JsonContext ctx(source);
  require_object(value, ctx);
  reject_unknown_members(value, {"type", "squares", "square_m", "marker_m", "dictionary"}, ctx);
  BoardConfig b;
  if (value.contains("type")) {
    const std::string t = read_string(value["type"], ctx.member("type"));
    if (t == "charuco") {
      b.type = BoardConfig::Type::kCharuco;
    } else if (t == "chessboard") {
      b.type = BoardConfig::Type::kChessboard;
    } else {
      ctx.member("type").fail("unknown board type \"" + t + "\"",
                              "use \"charuco\" or \"chessboard\"");
    }
  }
  if (value.contains("squares")) {
    const auto sq = read_finite_array(value["squares"], 2, ctx.member("squares"));
    for (int i = 0; i < 2; ++i) {
      if (sq[i] != std::floor(sq[i])) {
        ctx.member("squares").element(i).fail("not a whole number",
                                              "give square counts as integers");
      }
    }
    b.squares_x = static_cast<int>(sq[0]);
    b.squares_y = static_cast<int>(sq[1]);
  }
  if (value.contains("square_m"))
    b.square_m = read_finite_number(value["square_m"], ctx.member("square_m"));
  if (value.contains("marker_m"))
    b.marker_m = read_finite_number(value["marker_m"], ctx.member("marker_m"));
  if (value.contains("dictionary")) {
    b.dictionary = read_string(value["dictionary"], ctx.member("dictionary"));
  }
  validate_board(b, source);
  return b;
}

nlohmann::json board_to_json(const BoardConfig& b) {
  nlohmann::json j = {{"type", type_name(b.type)},
                      {"squares", {b.squares_x, b.squares_y}},
                      {"square_m", b.square_m}};
  if (b.type == BoardConfig::Type::kCharuco) {
    j["marker_m"] = b.marker_m;
    j["dictionary"] = b.dictionary;
  }
  return j;
}

std::vector<Eigen::Vector3d> board_corners(const BoardConfig& b) {
  std::vector<Eigen::Vector3d> out;
  if (b.type == BoardConfig::Type::kCharuco) {
    const auto board = detail::opencv_charuco_board(b);
    for (const cv::Point3f& p : board->chessboardCorners) out.emplace_back(p.x, p.y, p.z);
    return out;
  }
  for (int y = 0; y < b.squares_y - 1; ++y) {
    for (int x = 0; x < b.squares_x - 1; ++x) {
      out.emplace_back((x + 1) * b.square_m, (y + 1) * b.square_m, 0.0);
    }
  }
  return out;
}

GreyImage render_board(const BoardConfig& b, double dots_per_inch, double margin_m) {
  validate_board(b, "board");
  if (!(dots_per_inch >= 50.0 && dots_per_inch <= 2400.0)) {
    throw InputError("--dpi", "", "value " + std::to_string(dots_per_inch), "use 50..2400");
  }
  if (!(margin_m >= 0.0 && margin_m <= 0.2)) {
    throw InputError("--margin", "", "value " + std::to_string(margin_m), "use 0..0.2 m");
  }
  const int pps = pixels_per_square(b, dots_per_inch);
  const int margin = static_cast<int>(std::lround(margin_m / b.square_m * pps));
  const cv::Size size(b.squares_x * pps + 2 * margin, b.squares_y * pps + 2 * margin);
  cv::Mat img;
  if (b.type == BoardConfig::Type::kCharuco) {
    detail::opencv_charuco_board(b)->draw(size, img, margin, 1);
  } else {
    img = cv::Mat(size, CV_8UC1, cv::Scalar(255));
    for (int y = 0; y < b.squares_y; ++y) {
      for (int x = 0; x < b.squares_x; ++x) {
        if ((x + y) % 2 == 0) {
          img(cv::Rect(margin + x * pps, margin + y * pps, pps, pps)).setTo(cv::Scalar(0));
        }
      }
    }
  }
  GreyImage out;
  out.width = img.cols;
  out.height = img.rows;
  out.pixels.assign(img.datastart, img.dataend);
  return out;
}

void write_board_png(const BoardConfig& b, const std::filesystem::path& path, double dpi,
                     double margin_m) {
  const GreyImage g = render_board(b, dpi, margin_m);
  const cv::Mat img(g.height, g.width, CV_8UC1, const_cast<std::uint8_t*>(g.pixels.data()));
  std::vector<std::uint8_t> png;
  cv::imencode(".png", img, png);
  // Insert a pHYs chunk (pixels per metre) after IHDR (8-byte signature + 25-byte IHDR chunk).
  const int pps = pixels_per_square(b, dpi);
  const auto per_metre = static_cast<std::uint32_t>(std::lround(pps / b.square_m));
  std::string chunk;
  put_be32(chunk, 9);
  std::string body = "pHYs";
  put_be32(body, per_metre);
  put_be32(body, per_metre);
  body.push_back('\x01');
  chunk += body;
  put_be32(chunk, static_cast<std::uint32_t>(
                      crc32(0L, reinterpret_cast<const Bytef*>(body.data()), body.size())));
  std::string bytes(png.begin(), png.end());
  bytes.insert(33, chunk);
  write_file_atomically(path, bytes);
}

void write_board_pdf(const BoardConfig& b, const std::filesystem::path& path, double dpi,
                     double margin_m) {
  const GreyImage g = render_board(b, dpi, margin_m);
  // The page is the image's true size: board plus margin, in points (1/72 inch).
  const int pps = pixels_per_square(b, dpi);
  const double metres_per_pixel = b.square_m / pps;
  const double w_pt = g.width * metres_per_pixel / 0.0254 * 72.0;
  const double h_pt = g.height * metres_per_pixel / 0.0254 * 72.0;
  const std::string image = deflate(g.pixels);
  char buf[256];
  std::string content;
  std::snprintf(buf, sizeof buf, "q %.4f 0 0 %.4f 0 0 cm /Im0 Do Q\n", w_pt, h_pt);
  content += buf;
  // A caption in the bottom margin when there is room for it (text is 6 pt, about 2 mm).
  const double margin_pt = margin_m / 0.0254 * 72.0;
  if (margin_pt >= 10.0) {
    std::string caption = describe(b) + " - print at 100 % (actual size), check one square";
    std::string escaped;
    for (char c : caption) {
      if (c == '(' || c == ')' || c == '\\') escaped.push_back('\\');
      escaped.push_back(c);
    }
    std::snprintf(buf, sizeof buf, "BT /F1 6 Tf %.2f %.2f Td (", margin_pt, margin_pt * 0.35);
    content += buf + escaped + ") Tj ET\n";
  }
  std::vector<std::string> objects;
  objects.push_back("<< /Type /Catalog /Pages 2 0 R >>");
  objects.push_back("<< /Type /Pages /Kids [3 0 R] /Count 1 >>");
  std::snprintf(buf, sizeof buf,
                "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 %.4f %.4f] /Resources << /XObject "
                "<< /Im0 4 0 R >> /Font << /F1 6 0 R >> >> /Contents 5 0 R >>",
                w_pt, h_pt);
  objects.emplace_back(buf);
  std::snprintf(buf, sizeof buf,
                "<< /Type /XObject /Subtype /Image /Width %d /Height %d /ColorSpace /DeviceGray "
                "/BitsPerComponent 8 /Filter /FlateDecode /Length %zu >>\nstream\n",
                g.width, g.height, image.size());
  objects.push_back(std::string(buf) + image + "\nendstream");
  std::snprintf(buf, sizeof buf, "<< /Length %zu >>\nstream\n", content.size());
  objects.push_back(std::string(buf) + content + "endstream");
  objects.push_back("<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>");
  std::string pdf = "%PDF-1.4\n%\xe2\xe3\xcf\xd3\n";
  std::vector<std::size_t> offsets;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
  }
  const std::size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n0000000000 65535 f \n";
  for (std::size_t off : offsets) {
    std::snprintf(buf, sizeof buf, "%010zu 00000 n \n", off);
    pdf += buf;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) +
         " /Root 1 0 R >>\nstartxref\n" + std::to_string(xref) + "\n%%EOF\n";
  write_file_atomically(path, pdf);
}

}  // namespace drawerbench::calibration
