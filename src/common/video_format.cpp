#include "common/video_format.h"

#include <algorithm>
#include <cctype>

#include "common/error.h"

namespace voiceface {

std::string to_string(VideoFormat format) {
  switch (format) {
    case VideoFormat::mov: return "mov";
    case VideoFormat::webm: return "webm";
    default: return "mp4";
  }
}

const std::vector<VideoFormat>& video_formats() {
  static const std::vector<VideoFormat> all = {VideoFormat::mp4, VideoFormat::mov, VideoFormat::webm};
  return all;
}

VideoFormat parse_video_format(const std::string& name) {
  for (const VideoFormat f : video_formats())
    if (name == to_string(f)) return f;
  throw UsageError("unknown video format '" + name + "' (want mp4, mov or webm)");
}

std::optional<VideoFormat> video_format_for_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".mp4" || ext == ".m4v") return VideoFormat::mp4;
  if (ext == ".mov") return VideoFormat::mov;
  if (ext == ".webm") return VideoFormat::webm;
  return std::nullopt;
}

std::string extension_of(VideoFormat format) { return "." + to_string(format); }
bool supports_alpha(VideoFormat format) { return format != VideoFormat::mp4; }

VideoFormat resolve_video_format(const std::string& flag, const std::filesystem::path& output) {
  const std::optional<VideoFormat> named = video_format_for_extension(output);
  if (flag.empty()) return named.value_or(VideoFormat::mp4);
  const VideoFormat chosen = parse_video_format(flag);
  if (named && *named != chosen)
    throw UsageError(file_message(output.string(), "--format " + flag + " writes " + to_string(chosen) +
                                                       ", but the name says " + to_string(*named) + " (name it " +
                                                       output.stem().string() + extension_of(chosen) + ")"));
  return chosen;
}

}  // namespace voiceface
