#include "readers.h"

#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <unistd.h>

#include "audio/decode.h"
#include "audio/resample.h"
#include "common/error.h"
#include "model/model_file.h"
#include "render/face_renderer.h"
#include "render/style_file.h"
#include "track/openface_csv.h"

namespace voiceface::fuzz {
namespace {
namespace fs = std::filesystem;

// One scratch directory per process, under $TMPDIR, removed at exit (a crash leaves it
// behind in the temp dir, which is where it belongs).
class ScratchFiles {
public:
  ScratchFiles() {
    dir_ = fs::temp_directory_path() / ("voiceface-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  ~ScratchFiles() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Writes `bytes` to the file `name` in the scratch directory and returns its path.
  fs::path write(const std::string& name, std::string_view bytes) const {
    const fs::path path = dir_ / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("fuzz harness: cannot write " + path.string());
    return path;
  }

private:
  fs::path dir_;
};

fs::path scratch_file(const std::string& name, std::string_view bytes) {
  static const ScratchFiles files;
  return files.write(name, bytes);
}

// Runs `read` and turns the documented rejection into an outcome.
template <typename Read>
Outcome outcome_of(Read read) {
  try {
    read();
    return {true, {}};
  } catch (const InputError& e) {
    return {false, e.what()};
  }
}

void promise(bool kept, const std::string& what) {
  if (!kept) throw FindingError(what);
}

}  // namespace

Outcome openface_csv(std::string_view bytes) {
  return outcome_of([&] {
    const AuTrack track = read_openface_csv(scratch_file("track.csv", bytes));
    promise(track.frames() > 0 && !track.au_names().empty(), "read_openface_csv accepted a track without frames or AUs");
    promise(track.rate().num > 0 && track.rate().den > 0,
            "read_openface_csv gave frame rate " + std::to_string(track.rate().num) + "/" +
                std::to_string(track.rate().den));
    std::ostringstream text;
    write_openface_csv(track, text);
    AuTrack again;
    try {
      again = read_openface_csv(scratch_file("again.csv", text.str()));
    } catch (const InputError& e) {
      throw FindingError(std::string("a track read_openface_csv accepted does not read back once written: ") + e.what());
    }
    promise(again.frames() == track.frames(), "written and read back, the track has " + std::to_string(again.frames()) +
                                                  " frames instead of " + std::to_string(track.frames()));
    promise(again.au_names().size() == track.au_names().size(), "written and read back, the track has other AUs");
  });
}

Outcome audio(std::string_view bytes) {
  return outcome_of([&] {
    // No extension: decode_audio decides by content, and so does FFmpeg's probe.
    const AudioClip clip = decode_audio(scratch_file("audio", bytes));
    promise(clip.sample_rate > 0 && clip.channels > 0 && !clip.samples.empty(),
            "decode_audio accepted a clip at " + std::to_string(clip.sample_rate) + " Hz with " +
                std::to_string(clip.channels) + " channels and " + std::to_string(clip.samples.size()) + " samples");
    promise(clip.samples.size() % static_cast<std::size_t>(clip.channels) == 0,
            "decode_audio gave a partial frame");
    const AnalysisSignal signal = to_analysis(clip);
    const auto expected = std::llround(static_cast<double>(clip.frames()) * AnalysisSignal::kSampleRate / clip.sample_rate);
    promise(static_cast<long long>(signal.samples.size()) == expected,
            "to_analysis gave " + std::to_string(signal.samples.size()) + " samples for " +
                std::to_string(clip.frames()) + " frames at " + std::to_string(clip.sample_rate) + " Hz, not " +
                std::to_string(expected));
  });
}

Outcome model_file(std::string_view bytes) {
  const auto parse = [](const std::string& file) {
    return outcome_of([&] {
      const model::Model m = model::parse_model(file, "fuzz.vfm");
      const std::string written = model::serialize_model(m);
      try {
        model::parse_model(written, "again.vfm");
      } catch (const InputError& e) {
        throw FindingError(std::string("a model parse_model accepted does not parse back once serialized: ") + e.what());
      }
    });
  };
  std::string file(bytes);
  const Outcome as_given = parse(file);
  constexpr std::size_t kMagicBytes = 8, kChecksumBytes = 4;
  if (file.size() < kMagicBytes + kChecksumBytes || file.compare(0, kMagicBytes, "VFMODEL\x1a") != 0) return as_given;
  const std::size_t body = file.size() - kChecksumBytes;
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(file.data()), static_cast<uInt>(body)));
  const std::string stored = file.substr(body);
  for (std::size_t i = 0; i < kChecksumBytes; ++i) file[body + i] = static_cast<char>((crc >> (8 * i)) & 0xFFu);
  if (file.compare(body, kChecksumBytes, stored) == 0) return as_given;  // the checksum was right already
  return parse(file);
}

Outcome style_file(std::string_view bytes) {
  return outcome_of([&] {
    const render::FaceStyle style = render::load_style_file(scratch_file("style.json", bytes));
    render::FaceRenderer renderer(cv::Size(64, 64), style);
    renderer.render(render::FaceParams{});
    renderer.render(render::FaceParams{1, 1, 1, 1, 1, 1, 1, 1});
  });
}

Reader reader_named(std::string_view target) {
  if (target == "openface_csv") return openface_csv;
  if (target == "audio") return audio;
  if (target == "model_file") return model_file;
  if (target == "style_file") return style_file;
  return nullptr;
}

}  // namespace voiceface::fuzz
