#pragma once
// Style files: JSON that starts from a built-in style and overrides some of it
// (docs/face-rig.md lists every key). In its own target so that the core renderer
// depends on OpenCV alone.
//
//   {
//     "base": "anime",
//     "colours": {"hair": "#d0553f", "iris": "#2f8a4c"},
//     "proportions": {"eye_width": 0.12, "mouth_width": 0.12},
//     "hair": "short", "fringe": "curtain", "ears": true
//   }
#include <cstdint>
#include <filesystem>
#include <string>

#include "render/face_style.h"

namespace voiceface::render {

// Throws InputError "path: problem" for a missing or unreadable file, one larger than
// kMaxStyleFileBytes, invalid JSON, an unknown key, a value of the wrong type, a bad
// colour, a proportion out of its range or an unknown base style, hair or fringe.
inline constexpr std::uintmax_t kMaxStyleFileBytes = 1 << 20;
FaceStyle load_style_file(const std::filesystem::path& path);

// The same from text; `source` names it in messages.
FaceStyle parse_style(const std::string& json_text, const std::string& source);

}  // namespace voiceface::render
