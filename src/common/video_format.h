#pragma once
// The video containers voiceface writes, named as the command line names them. The muxer
// (src/mux) makes them; the jobs and the pipeline only choose one, so the choice lives
// here, below both.
//   mp4   H.264 + AAC: plays everywhere, no alpha
//   mov   ProRes 4444 + PCM: editors (Final Cut, Premiere, Resolve, After Effects), alpha
//   webm  VP9 + Opus: browsers and OBS, alpha
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace voiceface {

enum class VideoFormat { mp4, mov, webm };

// "mp4", "mov", "webm"
std::string to_string(VideoFormat format);
const std::vector<VideoFormat>& video_formats();
// UsageError naming the choices for any other name.
VideoFormat parse_video_format(const std::string& name);
// The format an output's extension names (.mp4 .m4v, .mov, .webm, in any case), if any.
std::optional<VideoFormat> video_format_for_extension(const std::filesystem::path& path);
// ".mp4", ".mov", ".webm"
std::string extension_of(VideoFormat format);
bool supports_alpha(VideoFormat format);

// The format of a video output: `flag` (--format) when given, else the one its
// extension names, else mp4. UsageError when the flag and a known extension disagree
// ("out.mp4" with --format webm), naming both.
VideoFormat resolve_video_format(const std::string& flag, const std::filesystem::path& output);

}  // namespace voiceface
