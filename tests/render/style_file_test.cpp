// Style files: a built-in base plus overrides; every mistake is an InputError naming the
// file.
#include <gtest/gtest.h>

#include "common/error.h"
#include "render/style_file.h"
#include "support/test_support.h"

namespace voiceface::render {
namespace {

using testing::ScratchDir;
using testing::write_text;

FaceStyle load(const ScratchDir& dir, const std::string& json) {
  const auto path = dir / "look.json";
  write_text(path, json);
  return load_style_file(path);
}

// Loads `json` expecting an InputError whose message names the file and contains `what`.
void expect_rejected(const std::string& json, const std::string& what) {
  ScratchDir dir;
  const auto path = dir / "look.json";
  write_text(path, json);
  try {
    load_style_file(path);
    ADD_FAILURE() << "accepted: " << json;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
  }
}

TEST(StyleFile, OverridesABuiltinBase) {
  ScratchDir dir;
  const FaceStyle style = load(dir, R"({
    "base": "anime",
    "colours": {"hair": "#d0553f", "iris": "#2F8A4C"},
    "proportions": {"eye_width": 0.12, "mouth_width": 0.2},
    "hair": "short", "fringe": "curtain", "ears": true
  })");
  const FaceStyle anime = builtin_style("anime");
  EXPECT_EQ(style.name, "look");
  EXPECT_EQ(style.hair, parse_colour("#d0553f"));
  EXPECT_EQ(style.iris, cv::Scalar(0x4c, 0x8a, 0x2f));
  EXPECT_FLOAT_EQ(style.eye_width, 0.12f);
  EXPECT_FLOAT_EQ(style.mouth_width, 0.2f);
  EXPECT_EQ(style.hair_style, Hair::short_hair);
  EXPECT_EQ(style.fringe, Fringe::curtain);
  EXPECT_TRUE(style.ears);
  // Everything not named comes from the base.
  EXPECT_EQ(style.skin, anime.skin);
  EXPECT_FLOAT_EQ(style.jaw_taper, anime.jaw_taper);
  EXPECT_FLOAT_EQ(style.eye_height, anime.eye_height);
}

TEST(StyleFile, BaseDefaultsToFriendlyAndEveryFieldIsSettable) {
  ScratchDir dir;
  std::string colours, proportions;
  for (const auto& f : colour_fields()) colours += std::string(colours.empty() ? "" : ",") + "\"" + f.name + "\": \"#102030\"";
  for (const auto& f : proportion_fields())
    proportions += std::string(proportions.empty() ? "" : ",") + "\"" + f.name + "\": " + std::to_string((f.min + f.max) / 2);
  const FaceStyle style = load(dir, "{\"colours\": {" + colours + "}, \"proportions\": {" + proportions + "}}");
  for (const auto& f : colour_fields()) EXPECT_EQ(style.*(f.member), cv::Scalar(0x30, 0x20, 0x10)) << f.name;
  for (const auto& f : proportion_fields()) EXPECT_FLOAT_EQ(style.*(f.member), (f.min + f.max) / 2) << f.name;
  EXPECT_EQ(load(dir, "{}").skin, builtin_style("friendly").skin);
}

TEST(StyleFile, RejectsBadJson) {
  expect_rejected(R"({"base": "anime",})", "invalid JSON");
  expect_rejected("", "invalid JSON");
  expect_rejected("[1, 2]", "JSON object");
}

TEST(StyleFile, RejectsUnknownKeys) {
  expect_rejected(R"({"bas": "anime"})", "unknown key 'bas'");
  expect_rejected(R"({"colours": {"skn": "#ffffff"}})", "unknown key 'colours.skn'");
  expect_rejected(R"({"proportions": {"nose_length": 0.1}})", "unknown key 'proportions.nose_length'");
}

TEST(StyleFile, RejectsBadValues) {
  expect_rejected(R"({"colours": {"skin": "#ffccz0"}})", "colours.skin");
  expect_rejected(R"({"colours": {"skin": "peach"}})", "not a colour");
  expect_rejected(R"({"colours": {"skin": 16777215}})", "must be a string");
  expect_rejected(R"({"colours": ["#ffffff"]})", "must be an object");
  expect_rejected(R"({"proportions": {"eye_width": "big"}})", "must be a number");
  expect_rejected(R"({"proportions": {"eye_width": 0.9}})", "outside");
  expect_rejected(R"({"base": "cubist"})", "unknown style 'cubist'");
  expect_rejected(R"({"hair": "mohawk"})", "unknown hair");
  expect_rejected(R"({"fringe": "side"})", "unknown fringe");
  expect_rejected(R"({"ears": "yes"})", "true or false");
}

TEST(StyleFile, MissingFileNamesIt) {
  ScratchDir dir;
  try {
    load_style_file(dir / "absent.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.json: no such style file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace voiceface::render
