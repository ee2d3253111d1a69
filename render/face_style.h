#pragma once
// How the cartoon face looks: colours, proportions and a few discrete features (hair,
// fringe, ears). The rig (render/rig.h) says how the face moves; the style says what it
// looks like. Built-in styles live here; render/style_file.h reads JSON overrides.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace voiceface::render {

enum class Hair { none, short_hair, long_hair };     // "none", "short", "long"
enum class Fringe { none, curtain, spiky, blunt };   // "none", "curtain", "spiky", "blunt"

// Colours are cv::Scalar in OpenCV's BGR order (parse_colour() turns "#rrggbb" into one).
// Proportions are fractions of the face region's smaller side; vertical positions are
// measured from the head's centre line (the ear line), positive downwards.
struct FaceStyle {
  std::string name;

  // ---- colours
  cv::Scalar background;      // behind the face (a background image replaces it)
  cv::Scalar skin;
  cv::Scalar skin_shade;      // neck, inner ear, nose
  cv::Scalar outline;         // head, ears, shirt, eye lids
  cv::Scalar hair;
  cv::Scalar hair_shine;      // the highlight band on the hair
  cv::Scalar eye_white;
  cv::Scalar iris;
  cv::Scalar iris_ring;       // the iris's dark rim
  cv::Scalar pupil;
  cv::Scalar highlight;       // catch lights in the eyes
  cv::Scalar brows;
  cv::Scalar lips;
  cv::Scalar mouth_line;      // the line between the lips and around the open mouth
  cv::Scalar mouth_interior;
  cv::Scalar teeth;
  cv::Scalar tongue;
  cv::Scalar blush;
  cv::Scalar shirt;

  // ---- proportions
  float head_width = 0.56f;     // ear to ear
  float head_height = 0.64f;    // crown to chin, mouth closed
  float jaw_taper = 0.0f;       // 0 round jaw .. 1 pointed chin
  float eye_y = 0.03f;          // eye centres below the centre line
  float eye_spacing = 0.25f;    // between the eye centres
  float eye_width = 0.11f;
  float eye_height = 0.11f;
  float eye_roundness = 0.5f;   // upper lid shape: 0.5 round .. 0.2 flat-topped
  float iris_width = 0.62f;     // fraction of the eye's width
  float iris_height = 0.75f;    // fraction of the eye's height
  float lash_thickness = 0.010f;
  float brow_length = 0.10f;
  float brow_thickness = 0.016f;
  float brow_gap = 0.045f;      // brow above the top of the eye
  float nose_y = 0.11f;
  float nose_size = 0.035f;
  float mouth_y = 0.18f;
  float mouth_width = 0.15f;
  float lip_thickness = 0.010f; // 0: no visible lips, a line only
  float jaw_travel = 0.10f;     // how far AU26 at full strength lowers the lower lip
  float outline_width = 0.008f;
  float blush_size = 0.055f;
  float blush_strength = 0.45f; // 0 none .. 1 full blush colour at rest

  // ---- features
  Hair hair_style = Hair::short_hair;
  Fringe fringe = Fringe::curtain;
  bool ears = true;
};

// "friendly" (round, warm, short hair) and "anime" (big eyes, long hair, pointed chin).
// Throws UsageError naming the known styles for any other name.
FaceStyle builtin_style(const std::string& name);
std::vector<std::string> builtin_style_names();

// "#rrggbb" (or "rrggbb", any case) -> BGR Scalar; throws UsageError otherwise.
cv::Scalar parse_colour(const std::string& text);
// BGR Scalar -> "#rrggbb".
std::string format_colour(const cv::Scalar& bgr);

// The style's named fields, so that style files, docs and tests can enumerate them.
struct ColourField {
  const char* name;
  cv::Scalar FaceStyle::*member;
};
struct ProportionField {
  const char* name;
  float FaceStyle::*member;
  float min, max;  // accepted range
};
const std::vector<ColourField>& colour_fields();
const std::vector<ProportionField>& proportion_fields();

// Enum <-> the names style files use. The parsers throw UsageError on unknown names.
Hair parse_hair(const std::string& text);
Fringe parse_fringe(const std::string& text);
std::string to_string(Hair hair);
std::string to_string(Fringe fringe);

}  // namespace voiceface::render
