#include "render/style_file.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/error.h"

namespace voiceface::render {

namespace {

using nlohmann::json;

std::string known(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string number(float v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", static_cast<double>(v));
  return text;
}

const std::vector<std::string> kTopLevel = {"base", "colours", "proportions", "hair", "fringe", "ears"};

// Every problem becomes an InputError naming the source and the key.
struct Reader {
  const std::string& source;
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(file_message(source, problem)); }

  const json& object(const json& j, const std::string& key) const {
    if (!j.is_object()) fail("'" + key + "' must be an object");
    return j;
  }
  std::string string(const json& j, const std::string& key) const {
    if (!j.is_string()) fail("'" + key + "' must be a string");
    return j.get<std::string>();
  }
  template <typename Parse>
  auto parse(const json& j, const std::string& key, Parse parse_value) const {
    const std::string text = string(j, key);
    try {
      return parse_value(text);
    } catch (const UsageError& e) {
      fail("'" + key + "': " + e.what());
    }
  }
};

}  // namespace

FaceStyle parse_style(const std::string& json_text, const std::string& source) {
  const Reader read{source};
  json doc;
  try {
    doc = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e788
    read.fail(std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object()) read.fail("a style file is a JSON object, e.g. {\"base\": \"anime\"}");
  for (const auto& [key, value] : doc.items())
    if (std::find(kTopLevel.begin(), kTopLevel.end(), key) == kTopLevel.end())
      read.fail("unknown key " + quoted_excerpt(key) + " (known: " + known(kTopLevel) + ")");

  FaceStyle style = doc.contains("base") ? read.parse(doc["base"], "base", builtin_style) : builtin_style("friendly");

  if (doc.contains("colours")) {
    for (const auto& [key, value] : read.object(doc["colours"], "colours").items()) {
      const auto& fields = colour_fields();
      const auto field = std::find_if(fields.begin(), fields.end(), [&name = key](const ColourField& f) { return name == f.name; });
      if (field == fields.end()) {
        std::vector<std::string> names;
        for (const auto& f : fields) names.emplace_back(f.name);
        read.fail("unknown key " + quoted_excerpt("colours." + key) + " (known: " + known(names) + ")");
      }
      style.*(field->member) = read.parse(value, "colours." + key, parse_colour);
    }
  }
  if (doc.contains("proportions")) {
    for (const auto& [key, value] : read.object(doc["proportions"], "proportions").items()) {
      const auto& fields = proportion_fields();
      const auto field = std::find_if(fields.begin(), fields.end(), [&name = key](const ProportionField& f) { return name == f.name; });
      if (field == fields.end()) {
        std::vector<std::string> names;
        for (const auto& f : fields) names.emplace_back(f.name);
        read.fail("unknown key " + quoted_excerpt("proportions." + key) + " (known: " + known(names) + ")");
      }
      if (!value.is_number()) read.fail("'proportions." + key + "' must be a number");
      const double v = value.get<double>();
      if (!(v >= field->min && v <= field->max))
        read.fail("'proportions." + key + "' is " + value.dump() + ", outside " + number(field->min) + " to " +
                  number(field->max));
      style.*(field->member) = static_cast<float>(v);
    }
  }
  if (doc.contains("hair")) style.hair_style = read.parse(doc["hair"], "hair", parse_hair);
  if (doc.contains("fringe")) style.fringe = read.parse(doc["fringe"], "fringe", parse_fringe);
  if (doc.contains("ears")) {
    if (!doc["ears"].is_boolean()) read.fail("'ears' must be true or false");
    style.ears = doc["ears"].get<bool>();
  }
  return style;
}

FaceStyle load_style_file(const std::filesystem::path& path) {
  // Read whole, so its size is checked first; a style file is a few hundred bytes.
  std::error_code size_error;
  const auto size = std::filesystem::file_size(path, size_error);
  if (!size_error && size > kMaxStyleFileBytes)
    throw InputError(file_message(path.string(), "is " + std::to_string(size) + " bytes; a style file is at most " +
                                                     std::to_string(kMaxStyleFileBytes >> 10) + " KiB"));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    throw InputError(file_message(path.string(), std::filesystem::exists(path, ec) ? "cannot read the style file"
                                                                                  : "no such style file"));
  }
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(file_message(path.string(), "cannot read the style file"));
  FaceStyle style = parse_style(text.str(), path.string());
  style.name = path.stem().string();
  return style;
}

}  // namespace voiceface::render
