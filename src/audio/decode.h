#pragma once
// Reading any audio file into an AudioClip, at the file's own sample rate and channel count.
//
// Which decoder reads a file is decided by its first bytes, not by its name:
//  - WAV (RIFF/RIFX/RF64), FLAC, Ogg and AIFF go to libsndfile, the reference reader for
//    those containers. If libsndfile cannot decode one (say, a WAV carrying MP3 or an Ogg
//    carrying Speex), FFmpeg gets a try; if FFmpeg cannot either, libsndfile's explanation
//    is the one reported, since it describes the container the file claims to be.
//  - Everything else (MP3, M4A/AAC, the audio track of an MP4/MKV/MOV video, Opus, ...) goes
//    to libavformat/libavcodec. The best audio stream is picked (av_find_best_stream), its
//    samples converted to interleaved float with libswresample, rate and channels kept.
//    Timestamps are not used to pad: the clip is the stream's decoded samples, start to
//    end, after the decoder has dropped the codec's priming samples (MP3's LAME header and
//    MP4's edit list say how many).
//
// Damaged files, the policy:
//  - A file cut inside its header (before the first sample) is an InputError.
//  - A WAV cut inside its data gives the samples that are present: the length the header
//    declares is not trusted. This is libsndfile's behaviour and FFmpeg's; it keeps audio
//    written by streaming tools (which leave the length field 0 or 0xFFFFFFFF) readable.
//    A cut in the middle of a frame drops that partial frame.
//  - Compressed streams with damaged packets in the middle keep the packets that decode;
//    the damaged ones are skipped, as the ffmpeg tool does.
//  - A file with no samples at all (an empty data chunk, a stream that decodes to nothing)
//    is an InputError: nothing downstream can render or analyse zero seconds.
//  - An MP4/M4A whose index (the 'moov' box, which ffmpeg writes at the end unless told
//    +faststart) was cut off cannot be decoded at all: an InputError that says so.
//  - Every sample must be a finite number within ±kMaxSampleMagnitude (60 dB above full
//    scale). A NaN, an infinity or a value like 1e30 in a float WAV is not sound but
//    damage: the file is refused (InputError naming the first bad sample by number, time
//    and channel) rather than rendered with a guess in its place. Replacing it with silence
//    would hide the damage, and the AAC encoder and the features cannot take it as it is.
//
// Limits (InputError beyond them, checked before or while decoding, so that a lying header
// or an endless stream costs neither time nor memory):
//  - sample rate kMinSampleRate..kMaxSampleRate (1 kHz to 768 kHz, from below telephone
//    speech to above studio masters): such a header is damaged, and the 16 kHz analysis
//    signal of a "1 Hz" file would hold 16000 samples for each of its own (and its video,
//    13 hours for a 1-second file);
//  - 1 to kMaxChannels channels (libsndfile's own limit);
//  - at most kMaxSamples samples in all channels together: 4 GiB as float, 6.2 hours of
//    48 kHz mono, 3.1 hours of 48 kHz stereo. An AudioClip is held in memory whole; an
//    AudioFile is not, but keeps the same limit so that both accept the same files.
//  A header's claimed length is only a hint: "10 hours" on a 1-second file reads the
//  1 second, and reserves at most 64 MiB on its word.
//
// Every failure is a voiceface::InputError whose message is "<path>: <problem>", e.g.
// "take.wav: corrupt or truncated header (libsndfile: Error in WAV file. No 'data' chunk
// marker.)". decode_audio may be called from several threads at once.
// libav's own logging is turned off for the whole process on first use (av_log is global),
// so that decoding never prints to stderr; the problems go into the exception instead.
// On first use, too, libav's single allocations are capped at kLibavMaxAlloc for the whole
// process (av_max_alloc is global): FFmpeg's demuxers allocate what a header declares, e.g.
// a WAV's LIST/INFO tag of 1.4 GB in a 500-byte file, before finding the file too short;
// capped, such a header fails (an InputError) instead of taking the memory.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "audio/audio_clip.h"
#include "audio/audio_source.h"

namespace voiceface {

// Decodes the whole file. The clip's source is the path as given.
AudioClip decode_audio(const std::filesystem::path& path);

// An audio file read as a stream (audio/audio_source.h), for inputs too long to hold:
// memory is one decoded block per open stream (16384 frames for libsndfile's formats,
// one codec frame for FFmpeg's), not the file. The constructor decodes the whole file
// once, making every check decode_audio makes (the same InputErrors, before any work
// starts) and counting its frames; each open() decodes it again from the start, giving
// exactly the samples decode_audio would hold. A file that no longer decodes to the same
// format and number of frames (it was replaced meanwhile) is an InputError on the stream.
class AudioFile final : public AudioSource {
public:
  explicit AudioFile(const std::filesystem::path& path);
  const AudioInfo& info() const override { return info_; }
  std::unique_ptr<AudioStream> open() const override;

private:
  std::filesystem::path path_;
  AudioInfo info_;
};

inline constexpr int kMinSampleRate = 1000;
inline constexpr int kMaxSampleRate = 768000;
inline constexpr int kMaxChannels = 1024;
inline constexpr std::int64_t kMaxSamples = std::int64_t{1} << 30;
inline constexpr float kMaxSampleMagnitude = 1000.0f;

// The largest single libav allocation (256 MiB). Far above any buffer the product needs
// (a 8192x8192 video frame's largest plane is 64 MiB, audio packets and frames are KBs).
inline constexpr std::size_t kLibavMaxAlloc = std::size_t{256} << 20;

// Silences libav's av_log and caps its allocations at kLibavMaxAlloc, for the whole process
// (idempotent). decode_audio calls it; other stages that use libav may call it too, before
// their first libav call.
void configure_libav();

}  // namespace voiceface
