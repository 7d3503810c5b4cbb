#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/input_error.hpp"
#include "core/common/json_fields.hpp"

using drawerbench::InputError;
using drawerbench::JsonContext;
using nlohmann::json;

TEST(InputError, MessageNamesSourceFieldProblemAndFix) {
  const InputError e("cal.json", "T_T_C.matrix[1]", "expected 4 numbers", "add the missing one");
  EXPECT_STREQ(e.what(),
               "cal.json: field 'T_T_C.matrix[1]': expected 4 numbers (fix: add the missing one)");
  EXPECT_EQ(e.field(), "T_T_C.matrix[1]");
}

TEST(JsonFields, ContextBuildsFieldPaths) {
  const JsonContext ctx("f.json");
  EXPECT_EQ(ctx.member("a").member("b").element(3).path(), "a.b[3]");
}

TEST(JsonFields, MissingMemberNamesTheField) {
  const json j = {{"x", 1}};
  try {
    drawerbench::require_member(j, "dh", JsonContext("robot.json"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "robot.json");
    EXPECT_EQ(e.field(), "dh");
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
  }
}

TEST(JsonFields, UnknownMemberIsRejectedWithTheAllowedOnes) {
  const json j = {{"name", "x"}, {"nmae", "y"}};
  try {
    drawerbench::reject_unknown_members(j, {"name"}, JsonContext("f.json", "robot"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot.nmae");
    EXPECT_NE(e.fix().find("name"), std::string::npos);
  }
}

TEST(JsonFields, NumbersMustBeFinite) {
  const JsonContext ctx("f.json", "v");
  EXPECT_DOUBLE_EQ(drawerbench::read_finite_number(json(1.5), ctx), 1.5);
  EXPECT_THROW(drawerbench::read_finite_number(json(nullptr), ctx), InputError);
  EXPECT_THROW(drawerbench::read_finite_number(json("1.0"), ctx), InputError);
  EXPECT_THROW(drawerbench::read_finite_number(json(std::numeric_limits<double>::quiet_NaN()), ctx),
               InputError);
  EXPECT_THROW(drawerbench::read_finite_number(json(std::numeric_limits<double>::infinity()), ctx),
               InputError);
}

TEST(JsonFields, ArrayOfWrongLengthNamesTheElementCount) {
  const JsonContext ctx("f.json", "q");
  try {
    drawerbench::read_finite_array(json::array({1, 2, 3}), 6, ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("6 numbers"), std::string::npos);
  }
  try {
    drawerbench::read_finite_array(json::array({1, "x"}), 2, ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "q[1]");
  }
}

TEST(JsonFields, SyntaxErrorAndMissingFileAreInputErrors) {
  EXPECT_THROW(drawerbench::parse_json_text("{\"a\": NaN}", "x.json"), InputError);
  EXPECT_THROW(drawerbench::parse_json_text("{\"a\": 1", "x.json"), InputError);
  // Valid syntax, but beyond a double: nlohmann throws out_of_range, which must not escape.
  EXPECT_THROW(drawerbench::parse_json_text("{\"a\": 1e999}", "x.json"), InputError);
  try {
    drawerbench::read_json_file("/nonexistent/dir/robot.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "/nonexistent/dir/robot.json");
  }
  const auto path = std::filesystem::temp_directory_path() / "drawerbench_test_ok.json";
  { std::ofstream(path) << R"({"a": [1, 2]})"; }
  EXPECT_EQ(drawerbench::read_json_file(path)["a"][1], 2);
  std::filesystem::remove(path);
}
