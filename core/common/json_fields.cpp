#include "core/common/json_fields.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/common/input_error.hpp"

namespace drawerbench {

JsonContext::JsonContext(std::string source, std::string path)
    : source_(std::move(source)), path_(std::move(path)) {}

JsonContext JsonContext::member(std::string_view key) const {
  return JsonContext(source_, path_.empty() ? std::string(key) : path_ + "." + std::string(key));
}

JsonContext JsonContext::element(std::size_t index) const {
  return JsonContext(source_, path_ + "[" + std::to_string(index) + "]");
}

void JsonContext::fail(const std::string& problem, const std::string& fix) const {
  throw InputError(source_, path_, problem, fix);
}

std::string describe_json_value(const nlohmann::json& value) {
  std::string text = value.dump();
  constexpr std::size_t kMax = 60;
  if (text.size() > kMax) text = text.substr(0, kMax) + "...";
  return std::string(value.type_name()) + " " + text;
}

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(source, "",
                     "not valid JSON at byte " + std::to_string(e.byte) + ": " + e.what(),
                     "correct the JSON syntax (NaN and Infinity are not JSON)");
  } catch (const nlohmann::json::out_of_range& e) {
    // A number too large for a double (1e999): valid JSON syntax, but not a value we can use.
    throw InputError(source, "", std::string("a number is out of range: ") + e.what(),
                     "write numbers within the range of a double");
  }
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string(), "", "cannot open the file for reading",
                     "check that the path exists and is readable");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "", "read error", "check the file and the disk");
  return parse_json_text(buffer.str(), path.string());
}

const nlohmann::json& require_object(const nlohmann::json& value, const JsonContext& ctx) {
  if (!value.is_object()) ctx.fail("expected a JSON object, got " + describe_json_value(value));
  return value;
}

const nlohmann::json& require_member(const nlohmann::json& object, std::string_view key,
                                     const JsonContext& ctx) {
  require_object(object, ctx);
  auto it = object.find(key);
  if (it == object.end()) {
    ctx.member(key).fail("required field is missing", "add \"" + std::string(key) + "\"");
  }
  return *it;
}

void reject_unknown_members(const nlohmann::json& object,
                            std::initializer_list<std::string_view> known, const JsonContext& ctx) {
  require_object(object, ctx);
  for (const auto& [key, value] : object.items()) {
    bool found = false;
    for (std::string_view k : known) found = found || (k == key);
    if (!found) {
      std::string allowed;
      for (std::string_view k : known) allowed += (allowed.empty() ? "" : ", ") + std::string(k);
      ctx.member(key).fail("unknown field", "remove it or use one of: " + allowed);
    }
  }
}

double read_finite_number(const nlohmann::json& value, const JsonContext& ctx) {
  if (!value.is_number()) ctx.fail("expected a number, got " + describe_json_value(value));
  const double v = value.get<double>();
  if (!std::isfinite(v)) ctx.fail("expected a finite number, got " + value.dump());
  return v;
}

std::string read_string(const nlohmann::json& value, const JsonContext& ctx) {
  if (!value.is_string()) ctx.fail("expected a string, got " + describe_json_value(value));
  return value.get<std::string>();
}

std::vector<double> read_finite_array(const nlohmann::json& value, std::size_t size,
                                      const JsonContext& ctx) {
  if (!value.is_array() || value.size() != size) {
    ctx.fail("expected an array of " + std::to_string(size) + " numbers, got " +
             describe_json_value(value));
  }
  std::vector<double> out;
  out.reserve(size);
  for (std::size_t i = 0; i < size; ++i)
    out.push_back(read_finite_number(value[i], ctx.element(i)));
  return out;
}

}  // namespace drawerbench
