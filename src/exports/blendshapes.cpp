#include "exports/blendshapes.h"

#include <algorithm>
#include <cmath>

#include "exports/intensity.h"
#include "exports/mouth_cues.h"
#include "track/shape.h"

namespace voiceface::exports {

namespace {

float unit(float v) { return std::clamp(v, 0.0f, 1.0f); }

using Rule = ArkitMapping::Rule;

}  // namespace

const std::vector<ArkitMapping>& arkit_mapping() {
  static const std::vector<ArkitMapping> mapping = {
      {"eyeBlinkLeft", {}, Rule::eye_blink},
      {"eyeLookDownLeft", {}},
      {"eyeLookInLeft", {}},
      {"eyeLookOutLeft", {}},
      {"eyeLookUpLeft", {}},
      {"eyeSquintLeft", {{"AU07", 1}}},
      {"eyeWideLeft", {{"AU05", 1}}},
      {"eyeBlinkRight", {}, Rule::eye_blink},
      {"eyeLookDownRight", {}},
      {"eyeLookInRight", {}},
      {"eyeLookOutRight", {}},
      {"eyeLookUpRight", {}},
      {"eyeSquintRight", {{"AU07", 1}}},
      {"eyeWideRight", {{"AU05", 1}}},
      {"jawForward", {}},
      {"jawLeft", {}},
      {"jawRight", {}},
      {"jawOpen", {{"AU26", 1}}},
      {"mouthClose", {}, Rule::mouth_close},
      {"mouthFunnel", {{"AU22", 1}}},
      {"mouthPucker", {{"AU18", 1}}},
      {"mouthLeft", {}},
      {"mouthRight", {}},
      {"mouthSmileLeft", {{"AU12", 1}}},
      {"mouthSmileRight", {{"AU12", 1}}},
      {"mouthFrownLeft", {{"AU15", 1}}},
      {"mouthFrownRight", {{"AU15", 1}}},
      {"mouthDimpleLeft", {{"AU14", 1}}},
      {"mouthDimpleRight", {{"AU14", 1}}},
      {"mouthStretchLeft", {{"AU20", 1}}},
      {"mouthStretchRight", {{"AU20", 1}}},
      {"mouthRollLower", {{"AU28", 1}}},
      {"mouthRollUpper", {{"AU28", 1}}},
      {"mouthShrugLower", {{"AU17", 1}}},
      {"mouthShrugUpper", {}},
      {"mouthPressLeft", {{"AU23", 1}, {"AU24", 1}}},
      {"mouthPressRight", {{"AU23", 1}, {"AU24", 1}}},
      {"mouthLowerDownLeft", {{"AU25", 0.5f}}},
      {"mouthLowerDownRight", {{"AU25", 0.5f}}},
      {"mouthUpperUpLeft", {{"AU10", 1}}},
      {"mouthUpperUpRight", {{"AU10", 1}}},
      {"browDownLeft", {{"AU04", 1}}},
      {"browDownRight", {{"AU04", 1}}},
      {"browInnerUp", {{"AU01", 1}}},
      {"browOuterUpLeft", {{"AU02", 1}}},
      {"browOuterUpRight", {{"AU02", 1}}},
      {"cheekPuff", {}},
      {"cheekSquintLeft", {{"AU06", 1}}},
      {"cheekSquintRight", {{"AU06", 1}}},
      {"noseSneerLeft", {{"AU09", 1}}},
      {"noseSneerRight", {{"AU09", 1}}},
      {"tongueOut", {}},
  };
  return mapping;
}

const std::vector<std::string>& arkit_blendshape_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ArkitMapping& m : arkit_mapping()) out.emplace_back(m.blendshape);
    return out;
  }();
  return names;
}

std::vector<float> arkit_weights(const AuTrack& track, std::int64_t frame) {
  const auto& mapping = arkit_mapping();
  std::vector<float> weights(mapping.size(), 0.0f);
  const float blink = eye_closure_from_au45(intensity(track, frame, "AU45"));
  for (std::size_t i = 0; i < mapping.size(); ++i) {
    const ArkitMapping& m = mapping[i];
    float w = 0;
    for (const AuDrive& d : m.drives) w += d.gain * intensity(track, frame, d.au) / 5.0f;
    if (m.rule == Rule::eye_blink) w = blink;
    if (m.rule == Rule::mouth_close) w = (intensity(track, frame, "AU26") - intensity(track, frame, "AU25")) / 5.0f;
    weights[i] = unit(w);
  }
  return weights;
}

const std::vector<Live2dParameter>& live2d_parameters() {
  static const std::vector<Live2dParameter> parameters = {
      {"ParamMouthOpenY", 0, 1, "(AU26 + 0.5 x AU25) / 3, clamped to 0-1"},
      {"ParamMouthForm", -1, 1, "(AU12 - AU15) / 3, clamped to -1..1: smile +, frown -"},
      {"ParamEyeLOpen", 0, 1, "1 - eye closure from AU45 (the rig's curve): 1 open, 0 shut"},
      {"ParamEyeROpen", 0, 1, "1 - eye closure from AU45 (the rig's curve): 1 open, 0 shut"},
      {"ParamCheek", 0, 1, "AU06 / 5"},
  };
  return parameters;
}

std::vector<float> live2d_values(const AuTrack& track, std::int64_t frame) {
  const float eyes = 1.0f - eye_closure_from_au45(intensity(track, frame, "AU45"));
  return {unit(mouth_opening(track, frame) / 3.0f),
          std::clamp((intensity(track, frame, "AU12") - intensity(track, frame, "AU15")) / 3.0f, -1.0f, 1.0f), eyes,
          eyes, unit(intensity(track, frame, "AU06") / 5.0f)};
}

}  // namespace voiceface::exports
