#pragma once
// Per-frame parameters for engines and rigs, from an AU track: Apple ARKit's 52
// blendshapes (what face-capture apps stream and most engines' face rigs accept) and
// Live2D / VBridger-style parameters. The mappings are documented in
// docs/track-format.md; shapes the AUs do not drive are 0.
#include <cstdint>
#include <string>
#include <vector>

#include "track/au_track.h"

namespace voiceface::exports {

// The 52 ARKit blendshape names (ARFaceAnchor.BlendShapeLocation), in Apple's order:
// left eye, right eye, jaw and mouth, brows, cheeks, nose, tongue.
const std::vector<std::string>& arkit_blendshape_names();

// One AU driving a blendshape linearly: weight = gain x intensity / 5, clamped to 0-1.
struct AuDrive {
  const char* au;
  float gain;
};
struct ArkitMapping {
  enum class Rule { linear, eye_blink, mouth_close };
  const char* blendshape;
  std::vector<AuDrive> drives;  // empty for a shape no AU drives (always 0)
  Rule rule = Rule::linear;
};
// The mapping, one entry per blendshape in arkit_blendshape_names() order. Two shapes
// have rules of their own: eyeBlinkLeft/Right follow the rig's AU45 curve
// (eye_closure_from_au45), and mouthClose is the jaw's opening the lips do not follow:
// clamp(AU26 / 5 - AU25 / 5, 0, 1).
const std::vector<ArkitMapping>& arkit_mapping();

// The 52 weights (0-1) at one frame, in arkit_blendshape_names() order.
std::vector<float> arkit_weights(const AuTrack& track, std::int64_t frame);

// Live2D / VBridger parameters.
struct Live2dParameter {
  const char* id;   // "ParamMouthOpenY"
  float min, max;   // the parameter's range in Cubism's standard model
  const char* rule; // for the docs
};
const std::vector<Live2dParameter>& live2d_parameters();
// Their values at one frame, in live2d_parameters() order:
//   ParamMouthOpenY  mouth_opening() / 3, clamped to 0-1
//   ParamMouthForm   (AU12 - AU15) / 3, clamped to -1..1 (smile +, frown -)
//   ParamEyeLOpen    1 - eye closure from AU45 (1 open, 0 shut); ParamEyeROpen the same
//   ParamCheek       AU06 / 5, clamped to 0-1
std::vector<float> live2d_values(const AuTrack& track, std::int64_t frame);

}  // namespace voiceface::exports
