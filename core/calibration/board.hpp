#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace drawerbench::calibration {

// A printed calibration board. ChArUco (OpenCV aruco layout, 4.6) is the default: its corners are
// identified by id, so a partly hidden board still gives usable corners; a plain chessboard is the
// fallback (the whole inner grid must be visible).
struct BoardConfig {
  enum class Type { kCharuco, kChessboard };
  Type type = Type::kCharuco;
  int squares_x = 8;  // squares along the board's x (columns)
  int squares_y = 6;  // squares along y (rows)
  double square_m = 0.035;
  double marker_m = 0.026;  // ChArUco only; < square_m
  std::string dictionary = "DICT_5X5_100";

  int corner_count() const { return (squares_x - 1) * (squares_y - 1); }
  double width_m() const { return squares_x * square_m; }
  double height_m() const { return squares_y * square_m; }
};

// JSON form (docs/formats.md, "Calibration board"):
//   {"type": "charuco", "squares": [8, 6], "square_m": 0.035, "marker_m": 0.026,
//    "dictionary": "DICT_5X5_100"}
// Missing members take the defaults above. Throws InputError naming source and field.
BoardConfig board_from_json(const nlohmann::json& value, const std::string& source);
nlohmann::json board_to_json(const BoardConfig& board);
// Checks sizes and the dictionary (it must hold enough markers for the board).
void validate_board(const BoardConfig& board, const std::string& source);

// The board's inner corners in the board frame (metres, z = 0), index = corner id, as OpenCV
// numbers them (ChArUco: chessboard corners row by row; chessboard: findChessboardCorners order).
std::vector<Eigen::Vector3d> board_corners(const BoardConfig& board);

// An 8-bit grey image of the board (row-major; 0 black, 255 white).
struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;
};

// The board drawn at `dots_per_inch` with a white margin of `margin_m` on every side.
GreyImage render_board(const BoardConfig& board, double dots_per_inch, double margin_m);

// Printable files at true scale: a PNG whose pHYs chunk carries the resolution, and a one-page
// PDF whose page is exactly the board plus its margin (print at 100 %, "actual size"). Both are
// written to a temporary file first and renamed, so a crash never leaves half a file. Throws
// InputError when the file cannot be written.
void write_board_png(const BoardConfig& board, const std::filesystem::path& path,
                     double dots_per_inch = 300.0, double margin_m = 0.01);
void write_board_pdf(const BoardConfig& board, const std::filesystem::path& path,
                     double dots_per_inch = 600.0, double margin_m = 0.01);

}  // namespace drawerbench::calibration
