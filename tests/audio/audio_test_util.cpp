#include "audio_test_util.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "support/test_support.h"

namespace voiceface::testing {

void make_fixture(const std::string& program, const std::vector<std::string>& args) {
  const RunResult result = run_program(program, args);
  if (result.exit_code != 0) {
    std::string command = program;
    for (const auto& a : args) command += " " + a;
    throw std::runtime_error("fixture command failed (exit " + std::to_string(result.exit_code) + "): " + command +
                             "\n" + result.err);
  }
}

std::vector<std::int64_t> soxi_values(const std::string& option, const std::vector<std::string>& files) {
  std::vector<std::string> args{option};
  args.insert(args.end(), files.begin(), files.end());
  const RunResult result = run_program("soxi", args);
  if (result.exit_code != 0) throw std::runtime_error("soxi failed: " + result.err);
  std::vector<std::int64_t> values;
  std::istringstream lines(result.out);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty()) values.push_back(std::stoll(line));
  }
  if (values.size() != files.size()) throw std::runtime_error("soxi gave " + std::to_string(values.size()) + " values for " + std::to_string(files.size()) + " files");
  return values;
}

std::vector<float> channel_of(const AudioClip& clip, int channel) {
  std::vector<float> out(static_cast<std::size_t>(clip.frames()));
  for (std::size_t f = 0; f < out.size(); ++f) {
    out[f] = clip.samples[f * static_cast<std::size_t>(clip.channels) + static_cast<std::size_t>(channel)];
  }
  return out;
}

double rms(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  end = std::min(end, x.size());
  if (begin >= end) return 0.0;
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) sum += static_cast<double>(x[i]) * x[i];
  return std::sqrt(sum / static_cast<double>(end - begin));
}

float peak(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  end = std::min(end, x.size());
  float p = 0.0f;
  for (std::size_t i = begin; i < end; ++i) p = std::max(p, std::abs(x[i]));
  return p;
}

namespace {
// Correlation of a[i] with b[i + lag] for i in [begin, end), clipped to where b exists.
double windowed_correlation(const std::vector<float>& a, const std::vector<float>& b, long lag, long begin, long end) {
  begin = std::max({begin, 0L, -lag});
  end = std::min({end, static_cast<long>(a.size()), static_cast<long>(b.size()) - lag});
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (long i = begin; i < end; ++i) {
    const double x = a[static_cast<std::size_t>(i)], y = b[static_cast<std::size_t>(i + lag)];
    ab += x * y;
    aa += x * x;
    bb += y * y;
  }
  if (aa <= 0.0 || bb <= 0.0) return 0.0;
  return ab / std::sqrt(aa * bb);
}
}  // namespace

double correlation_at(const std::vector<float>& a, const std::vector<float>& b, long lag) {
  return windowed_correlation(a, b, lag, 0, static_cast<long>(a.size()));
}

Alignment align(const std::vector<float>& a, const std::vector<float>& b, int rate, long max_lag) {
  const long window = std::min<long>(rate, static_cast<long>(a.size()) / 2);
  const long begin = (static_cast<long>(a.size()) - window) / 2;
  Alignment best{0, -2.0};
  for (long lag = -max_lag; lag <= max_lag; ++lag) {
    const double c = windowed_correlation(a, b, lag, begin, begin + window);
    if (c > best.correlation) best = {lag, c};
  }
  best.correlation = correlation_at(a, b, best.lag);
  return best;
}

std::vector<float> sine(int rate, std::int64_t frames, double frequency, double amplitude) {
  std::vector<float> out(static_cast<std::size_t>(frames));
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = static_cast<float>(amplitude * std::sin(2.0 * M_PI * frequency * static_cast<double>(i) / rate));
  }
  return out;
}

int zero_crossings(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  end = std::min(end, x.size());
  int count = 0;
  for (std::size_t i = begin + 1; i < end; ++i) {
    if ((x[i - 1] < 0.0f) != (x[i] < 0.0f)) ++count;
  }
  return count;
}

}  // namespace voiceface::testing
