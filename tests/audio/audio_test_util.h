#pragma once
// Helpers shared by the audio tests: making fixtures with the sox and ffmpeg tools,
// pulling channels out of a clip, and comparing signals that a lossy codec has delayed.
#include <cstdint>
#include <string>
#include <vector>

#include "audio/audio_clip.h"

namespace voiceface::testing {

// Runs a tool that makes a fixture; throws (failing the test) with its stderr if it fails.
void make_fixture(const std::string& program, const std::vector<std::string>& args);

// sox's own reading of a file's header ("soxi -s"/"-r"/"-c"), one value per file: an
// independent reference for the decoder. One soxi run for the whole list.
std::vector<std::int64_t> soxi_values(const std::string& option, const std::vector<std::string>& files);

// One channel of an interleaved clip.
std::vector<float> channel_of(const AudioClip& clip, int channel);

double rms(const std::vector<float>& x, std::size_t begin = 0, std::size_t end = SIZE_MAX);
float peak(const std::vector<float>& x, std::size_t begin = 0, std::size_t end = SIZE_MAX);

// Normalised correlation of a[i] with b[i + lag] over the samples both have.
double correlation_at(const std::vector<float>& a, const std::vector<float>& b, long lag);

// The lag in [-max_lag, max_lag] at which b best matches a (b[i + lag] ~ a[i]), found on
// a one-second window at `rate` from the middle of a, and the correlation over the whole
// overlap at that lag. Lossy codecs may shift the signal by their priming delay; this is
// how a test finds that shift instead of assuming it.
struct Alignment {
  long lag = 0;
  double correlation = 0.0;
};
Alignment align(const std::vector<float>& a, const std::vector<float>& b, int rate, long max_lag);

// A sine of `frequency` Hz, `amplitude`, sampled at `rate` for `frames` samples.
std::vector<float> sine(int rate, std::int64_t frames, double frequency, double amplitude);

// Sign changes between consecutive samples in [begin, end).
int zero_crossings(const std::vector<float>& x, std::size_t begin, std::size_t end);

}  // namespace voiceface::testing
