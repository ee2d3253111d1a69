#include "render/face_style.h"

#include <cctype>
#include <cstdio>

#include "common/error.h"

namespace voiceface::render {

namespace {

// Colours are written here as 0xRRGGBB, the way designers and style files give them.
cv::Scalar rgb(unsigned hex) {
  return cv::Scalar((hex) & 0xff, (hex >> 8) & 0xff, (hex >> 16) & 0xff);
}

FaceStyle friendly_style() {
  FaceStyle s;
  s.name = "friendly";
  s.background = rgb(0xcfe6ee);
  s.skin = rgb(0xf7d5b8);
  s.skin_shade = rgb(0xeab898);
  s.outline = rgb(0x5c3b2e);
  s.hair = rgb(0x5e3b27);
  s.hair_shine = rgb(0x85593d);
  s.eye_white = rgb(0xfdfdfa);
  s.iris = rgb(0x7a5232);
  s.iris_ring = rgb(0x40291a);
  s.pupil = rgb(0x24160f);
  s.highlight = rgb(0xffffff);
  s.brows = rgb(0x4e3122);
  s.lips = rgb(0xe0918a);
  s.mouth_line = rgb(0x7a3530);
  s.mouth_interior = rgb(0x5c1f26);
  s.teeth = rgb(0xf9f8f2);
  s.tongue = rgb(0xe06a70);
  s.blush = rgb(0xf59393);
  s.shirt = rgb(0x4f7cc2);
  // Proportions: the defaults in the struct are this style's.
  return s;
}

FaceStyle anime_style() {
  FaceStyle s;
  s.name = "anime";
  s.background = rgb(0xf4e9f4);
  s.skin = rgb(0xfde7da);
  s.skin_shade = rgb(0xf2c7b5);
  s.outline = rgb(0x4a3140);
  s.hair = rgb(0x3e4282);
  s.hair_shine = rgb(0x7479c9);
  s.eye_white = rgb(0xfbfbff);
  s.iris = rgb(0x4a7fdb);
  s.iris_ring = rgb(0x1f2d63);
  s.pupil = rgb(0x17193a);
  s.highlight = rgb(0xffffff);
  s.brows = rgb(0x262852);
  s.lips = rgb(0xf2a5a5);
  s.mouth_line = rgb(0x6e2b38);
  s.mouth_interior = rgb(0x7c2a37);
  s.teeth = rgb(0xfefefe);
  s.tongue = rgb(0xf08290);
  s.blush = rgb(0xff8ea4);
  s.shirt = rgb(0xf59fb3);

  s.head_width = 0.54f;
  s.head_height = 0.63f;
  s.jaw_taper = 0.45f;
  s.eye_y = 0.045f;
  s.eye_spacing = 0.24f;
  s.eye_width = 0.125f;
  s.eye_height = 0.145f;
  s.eye_roundness = 0.28f;
  s.iris_width = 0.64f;
  s.iris_height = 0.86f;
  s.lash_thickness = 0.016f;
  s.brow_length = 0.09f;
  s.brow_thickness = 0.010f;
  s.brow_gap = 0.04f;
  s.nose_y = 0.125f;
  s.nose_size = 0.018f;
  s.mouth_y = 0.195f;
  s.mouth_width = 0.10f;
  s.lip_thickness = 0.0f;
  s.jaw_travel = 0.085f;
  s.outline_width = 0.007f;
  s.blush_size = 0.05f;
  s.blush_strength = 0.55f;
  s.hair_style = Hair::long_hair;
  s.fringe = Fringe::spiky;
  s.ears = false;
  return s;
}

std::string joined_names() {
  std::string out;
  for (const auto& n : builtin_style_names()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

std::vector<std::string> builtin_style_names() { return {"friendly", "anime"}; }

FaceStyle builtin_style(const std::string& name) {
  if (name == "friendly") return friendly_style();
  if (name == "anime") return anime_style();
  throw UsageError("unknown style '" + name + "' (built-in styles: " + joined_names() +
                   "; or give a .json style file)");
}

cv::Scalar parse_colour(const std::string& text) {
  const std::string digits = !text.empty() && text[0] == '#' ? text.substr(1) : text;
  unsigned value = 0;
  bool ok = digits.size() == 6;
  for (std::size_t i = 0; ok && i < digits.size(); ++i) {
    const int d = hex_digit(digits[i]);
    ok = d >= 0;
    value = value * 16 + static_cast<unsigned>(d < 0 ? 0 : d);
  }
  if (!ok) throw UsageError("'" + text + "' is not a colour (want #rrggbb, e.g. #ffcc99)");
  return rgb(value);
}

std::string format_colour(const cv::Scalar& bgr) {
  auto channel = [](double v) { return static_cast<unsigned>(v < 0 ? 0 : v > 255 ? 255 : v + 0.5); };
  char text[8];
  std::snprintf(text, sizeof text, "#%02x%02x%02x", channel(bgr[2]), channel(bgr[1]), channel(bgr[0]));
  return text;
}

const std::vector<ColourField>& colour_fields() {
  static const std::vector<ColourField> fields = {
      {"background", &FaceStyle::background}, {"skin", &FaceStyle::skin},
      {"skin_shade", &FaceStyle::skin_shade}, {"outline", &FaceStyle::outline},
      {"hair", &FaceStyle::hair},             {"hair_shine", &FaceStyle::hair_shine},
      {"eye_white", &FaceStyle::eye_white},   {"iris", &FaceStyle::iris},
      {"iris_ring", &FaceStyle::iris_ring},   {"pupil", &FaceStyle::pupil},
      {"highlight", &FaceStyle::highlight},   {"brows", &FaceStyle::brows},
      {"lips", &FaceStyle::lips},             {"mouth_line", &FaceStyle::mouth_line},
      {"mouth_interior", &FaceStyle::mouth_interior}, {"teeth", &FaceStyle::teeth},
      {"tongue", &FaceStyle::tongue},         {"blush", &FaceStyle::blush},
      {"shirt", &FaceStyle::shirt},
  };
  return fields;
}

// The ranges keep every feature inside the face region and the face recognisable; they
// are generous on purpose (a style file is a design tool).
const std::vector<ProportionField>& proportion_fields() {
  static const std::vector<ProportionField> fields = {
      {"head_width", &FaceStyle::head_width, 0.30f, 0.80f},
      {"head_height", &FaceStyle::head_height, 0.35f, 0.80f},
      {"jaw_taper", &FaceStyle::jaw_taper, 0.0f, 1.0f},
      {"eye_y", &FaceStyle::eye_y, -0.10f, 0.12f},
      {"eye_spacing", &FaceStyle::eye_spacing, 0.10f, 0.40f},
      {"eye_width", &FaceStyle::eye_width, 0.03f, 0.20f},
      {"eye_height", &FaceStyle::eye_height, 0.02f, 0.22f},
      {"eye_roundness", &FaceStyle::eye_roundness, 0.1f, 1.0f},
      {"iris_width", &FaceStyle::iris_width, 0.0f, 1.0f},
      {"iris_height", &FaceStyle::iris_height, 0.0f, 1.2f},
      {"lash_thickness", &FaceStyle::lash_thickness, 0.0f, 0.04f},
      {"brow_length", &FaceStyle::brow_length, 0.0f, 0.20f},
      {"brow_thickness", &FaceStyle::brow_thickness, 0.0f, 0.05f},
      {"brow_gap", &FaceStyle::brow_gap, 0.0f, 0.12f},
      {"nose_y", &FaceStyle::nose_y, 0.0f, 0.20f},
      {"nose_size", &FaceStyle::nose_size, 0.0f, 0.08f},
      {"mouth_y", &FaceStyle::mouth_y, 0.08f, 0.28f},
      {"mouth_width", &FaceStyle::mouth_width, 0.04f, 0.30f},
      {"lip_thickness", &FaceStyle::lip_thickness, 0.0f, 0.03f},
      {"jaw_travel", &FaceStyle::jaw_travel, 0.0f, 0.15f},
      {"outline_width", &FaceStyle::outline_width, 0.0f, 0.03f},
      {"blush_size", &FaceStyle::blush_size, 0.0f, 0.12f},
      {"blush_strength", &FaceStyle::blush_strength, 0.0f, 1.0f},
  };
  return fields;
}

Hair parse_hair(const std::string& text) {
  if (text == "none") return Hair::none;
  if (text == "short") return Hair::short_hair;
  if (text == "long") return Hair::long_hair;
  throw UsageError("unknown hair '" + text + "' (want none, short or long)");
}

Fringe parse_fringe(const std::string& text) {
  if (text == "none") return Fringe::none;
  if (text == "curtain") return Fringe::curtain;
  if (text == "spiky") return Fringe::spiky;
  if (text == "blunt") return Fringe::blunt;
  throw UsageError("unknown fringe '" + text + "' (want none, curtain, spiky or blunt)");
}

std::string to_string(Hair hair) {
  switch (hair) {
    case Hair::none: return "none";
    case Hair::short_hair: return "short";
    case Hair::long_hair: return "long";
  }
  return "?";
}

std::string to_string(Fringe fringe) {
  switch (fringe) {
    case Fringe::none: return "none";
    case Fringe::curtain: return "curtain";
    case Fringe::spiky: return "spiky";
    case Fringe::blunt: return "blunt";
  }
  return "?";
}

}  // namespace voiceface::render
