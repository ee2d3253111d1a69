// The hostile corpus (make_corpus.sh, README.md) against render, make, predict and
// compare: each file is run through every command that reads its kind of input. Each run
// must end with its documented exit code (3 bad input, 4 cannot write, 0 where the file
// must work), name the file and the problem in a one-line message, leave nothing in the
// output directory (hidden temporary files included) unless it succeeded, and stay within
// bounds: 60 s of wall-clock time (it is killed after that), 4 GiB of address space and
// 1 GiB resident (hostile_support.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <thread>

#include "hostile/hostile_support.h"
#include "mux/mp4_probe.h"
#include "support/test_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

std::string in_corpus(const std::string& name) { return (corpus() / name).string(); }

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Options every run gets: one thread (the machine is shared; the results do not depend on
// it) and no progress output, so that stderr holds the error line alone.
std::vector<std::string> voiceface_args(std::vector<std::string> args) {
  args.insert(args.begin(), {"--quiet", "--threads", "1"});
  return args;
}

// The bounds (hostile_support.h), asserted for every run.
void expect_bounded(const RunSpec& spec, const BoundedRun& run) {
  EXPECT_FALSE(run.timed_out) << describe_run(spec, run);
  EXPECT_LE(run.max_resident_kb, spec.bounds.max_resident_kb) << describe_run(spec, run);
}

// A failed run: its exit code, one line on stderr naming `culprit` (as given on the
// command line) and saying `problem`, and nothing left in `out_dir`.
void expect_refused(const RunSpec& spec, const BoundedRun& run, int exit_code, const std::string& culprit,
                    const std::string& problem, const fs::path& out_dir) {
  expect_bounded(spec, run);
  EXPECT_EQ(run.exit_code, exit_code) << describe_run(spec, run);
  EXPECT_NE(run.err.find(culprit + ": "), std::string::npos) << describe_run(spec, run);
  EXPECT_NE(run.err.find(problem), std::string::npos) << "want: " << problem << "\n" << describe_run(spec, run);
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << describe_run(spec, run);
  EXPECT_LT(run.err.size(), 1000u) << "a message that long is not a message";
  EXPECT_EQ(list_tree(out_dir), std::vector<std::string>{}) << describe_run(spec, run);
}

// ---------------------------------------------------------------- the matrix

enum class Command { render, make, predict, compare };
enum class Kind { audio, track, model, style };

const char* name_of(Command c) {
  switch (c) {
    case Command::render: return "Render";
    case Command::make: return "Make";
    case Command::predict: return "Predict";
    case Command::compare: return "Compare";
  }
  return "?";
}

std::vector<Command> commands_reading(Kind kind) {
  switch (kind) {
    case Kind::audio: return {Command::render, Command::make, Command::predict, Command::compare};
    case Kind::track: return {Command::render, Command::compare};
    case Kind::model: return {Command::make, Command::predict, Command::compare};
    case Kind::style: return {Command::render, Command::make, Command::compare};
  }
  return {};
}

// What a run must end with.
struct Outcome {
  int exit_code = 0;
  std::string problem;  // failures: what the message says about the file
  // Successes: frames of the video (rows of predict's track) between these, and the
  // video's audio channels (0: not checked).
  std::int64_t min_frames = 1, max_frames = 1 << 30;
  int audio_channels = 0;
};

Outcome refused(const std::string& problem, int exit_code = 3) { return {exit_code, problem}; }
Outcome works(std::int64_t min_frames, std::int64_t max_frames, int audio_channels = 0) {
  return {0, "", min_frames, max_frames, audio_channels};
}

struct HostileCase {
  std::string name;
  Kind kind;
  std::string file;  // in the corpus
  Outcome outcome;  // with every command that reads it
};

struct MatrixRun {
  HostileCase hostile;
  Command command;
};
void PrintTo(const MatrixRun& r, std::ostream* out) { *out << r.hostile.name << " x " << name_of(r.command); }

// The command line that feeds `file` to `command` as its `kind` of input; the other
// inputs are the corpus's intact ones. Small frames: the cases are about the inputs.
std::vector<std::string> command_line(Kind kind, Command command, const std::string& file, const fs::path& out) {
  const std::string speech = in_corpus("speech.wav"), track = in_corpus("speech.csv");
  const std::string video = (out / "face.mp4").string(), csv = (out / "track.csv").string();
  const std::string audio = kind == Kind::audio ? file : speech;
  std::vector<std::string> style;
  if (kind == Kind::style) style = {"--style", file};
  std::vector<std::string> args;
  switch (command) {
    case Command::render:
      args = {"render", "--audio", audio, "--track", kind == Kind::track ? file : track, "-o", video, "--size", "128x128"};
      break;
    case Command::make:
      args = {"make", audio, "-o", video, "--size", "128x128"};
      if (kind == Kind::model) args.insert(args.end(), {"--model", file});
      break;
    case Command::predict:
      args = {"predict", audio, "-o", csv};
      if (kind == Kind::model) args.insert(args.end(), {"--model", file});
      break;
    case Command::compare:
      args = {"compare", "--audio", audio, "-o", video, "--size", "320x240"};
      if (kind == Kind::track) args.insert(args.end(), {"--track", "Hostile=" + file});
      if (kind == Kind::model) args.insert(args.end(), {"--model", "Hostile=" + file});
      if (kind == Kind::audio || kind == Kind::style)
        args.insert(args.end(), {"--track", "OpenFace=" + track, "--model", "Ours="});
      break;
  }
  args.insert(args.end(), style.begin(), style.end());
  return args;
}

// A successful run wrote exactly its output, and it is what it should be: a finished
// H.264 + AAC video with the expected number of frames, or a track with that many rows.
void expect_made(const RunSpec& spec, const BoundedRun& run, Command command, const Outcome& want,
                 const fs::path& out) {
  expect_bounded(spec, run);
  ASSERT_EQ(run.exit_code, 0) << describe_run(spec, run);
  if (command == Command::predict) {
    ASSERT_EQ(list_tree(out), std::vector<std::string>{"track.csv"});
    const std::string text = read_text(out / "track.csv");
    const auto rows = std::count(text.begin(), text.end(), '\n') - 1;  // after the header
    EXPECT_GE(rows, want.min_frames) << text.substr(0, 500);
    EXPECT_LE(rows, want.max_frames) << text.substr(0, 500);
    return;
  }
  ASSERT_EQ(list_tree(out), std::vector<std::string>{"face.mp4"});
  const Mp4Info info = probe_mp4(out / "face.mp4");
  ASSERT_TRUE(info.video() && info.audio()) << describe_run(spec, run);
  EXPECT_EQ(info.video()->codec_name, "h264");
  EXPECT_EQ(info.audio()->codec_name, "aac");
  EXPECT_GE(info.video()->decoded_frames, want.min_frames) << describe_run(spec, run);
  EXPECT_LE(info.video()->decoded_frames, want.max_frames) << describe_run(spec, run);
  if (want.audio_channels) {
    EXPECT_EQ(info.audio()->channels, want.audio_channels);
  }
}

class Hostile : public ::testing::TestWithParam<MatrixRun> {};

TEST_P(Hostile, DocumentedOutcomeWithinBounds) {
  const HostileCase& c = GetParam().hostile;
  const Command command = GetParam().command;
  const Outcome& want = c.outcome;
  ScratchDir out;
  const std::string file = in_corpus(c.file);
  ASSERT_TRUE(fs::exists(fs::symlink_status(file))) << file << " is not in the corpus";
  RunSpec spec;
  spec.args = voiceface_args(command_line(c.kind, command, file, out.path()));
  const BoundedRun run = run_bounded(spec);
  if (want.exit_code == 0)
    expect_made(spec, run, command, want, out.path());
  else
    expect_refused(spec, run, want.exit_code, file, want.problem, out.path());
}

// 0.4 s of speech at 30 fps is 12 frames; the 1-second files cut to two thirds keep
// between 1 and 29 frames' worth (how much survives depends on the codec's packets).
const Outcome kCutShortWorks = works(1, 29);
const Outcome kWholeExcerpt = works(12, 12);

std::vector<HostileCase> audio_cases() {
  const Outcome no_index = refused("truncated or damaged MP4/M4A: its index (the 'moov' box");
  return {
      {"ZeroLengthWav", Kind::audio, "audio-zero-length.wav", refused("empty file")},
      {"HeaderOnlyWav", Kind::audio, "audio-header-only.wav", refused("contains no audio samples")},
      {"WavCutShort", Kind::audio, "audio-cut-short.wav", kCutShortWorks},
      {"FlacCutShort", Kind::audio, "audio-cut-short.flac", kCutShortWorks},
      {"OggCutShort", Kind::audio, "audio-cut-short.ogg", kCutShortWorks},
      {"Mp3CutShort", Kind::audio, "audio-cut-short.mp3", kCutShortWorks},
      {"M4aCutShort", Kind::audio, "audio-cut-short.m4a", no_index},
      {"Mp4CutShort", Kind::audio, "audio-cut-short.mp4", no_index},
      {"FaststartM4aCutShort", Kind::audio, "audio-cut-short-faststart.m4a", kCutShortWorks},
      // The decoder goes by the content: an MP3 named .wav is an MP3 (LAME's padding may
      // leave a frame more).
      {"Mp3NamedWav", Kind::audio, "audio-mp3-named.wav", works(12, 13)},
      {"TextNamedWav", Kind::audio, "audio-text-named.wav", refused("not an audio file")},
      {"FloatNaN", Kind::audio, "audio-float-nan.wav", refused("sample 4800 (at 0.100 s, channel 1 of 1) is NaN")},
      {"FloatInfinity", Kind::audio, "audio-float-infinity.wav",
       refused("sample 9600 (at 0.200 s, channel 1 of 1) is +infinity")},
      {"FloatHuge", Kind::audio, "audio-float-huge.wav", refused("sample 4800 (at 0.100 s, channel 1 of 1) is 1e+30")},
      {"OneSample", Kind::audio, "audio-one-sample.wav", works(1, 1)},
      {"SampleRate0Hz", Kind::audio, "audio-rate-0hz.wav", refused("unsupported sample rate 0 Hz")},
      {"SampleRate1Hz", Kind::audio, "audio-rate-1hz.wav", refused("unsupported sample rate 1 Hz")},
      {"SampleRate10MHz", Kind::audio, "audio-rate-10mhz.wav", refused("unsupported sample rate 10000000 Hz")},
      // More channels than AAC carries: the video's sound is their mean, in mono.
      {"ThirtyTwoChannels", Kind::audio, "audio-32-channels.wav", works(12, 12, 1)},
      {"HeaderClaimsTenHours", Kind::audio, "audio-claims-10-hours.wav", works(30, 30)},
  };
}

std::vector<HostileCase> track_cases() {
  return {
      {"CsvMissingField", Kind::track, "csv-missing-field.csv", refused("line 6: 39 fields, but the header has 40")},
      {"CsvDuplicateColumn", Kind::track, "csv-duplicate-column.csv", refused("column 'AU12_r' appears twice")},
      {"CsvNonNumeric", Kind::track, "csv-non-numeric.csv", refused("line 6: column 'AU12_r': 'lots' is not a finite number")},
      {"CsvNaN", Kind::track, "csv-nan.csv", refused("line 6: column 'AU12_r': 'nan' is not a finite number")},
      {"CsvMegabyteField", Kind::track, "csv-overlong-field.csv", refused("line 6: longer than 65536 bytes")},
      {"CsvUnsortedFrames", Kind::track, "csv-unsorted.csv", refused("line 7: timestamp")},
      {"CsvRepeatedFrame", Kind::track, "csv-repeated-frame.csv", refused("does not increase")},
      {"CsvCrlf", Kind::track, "csv-crlf.csv", kWholeExcerpt},
      {"CsvByteOrderMark", Kind::track, "csv-bom.csv", kWholeExcerpt},
      {"CsvEmpty", Kind::track, "csv-empty.csv", refused("empty file")},
      {"CsvHeaderOnly", Kind::track, "csv-header-only.csv", refused("no frames after the header")},
      {"CsvTenMillionRows", Kind::track, "csv-10-million-rows.csv", refused("line 4000002: more than 4000000 frames")},
      {"CsvSparse5GiB", Kind::track, "csv-sparse-5gib.csv", refused("bytes; an AU track is at most 4 GiB")},
  };
}

std::vector<HostileCase> model_cases() {
  return {
      {"ModelTruncated", Kind::model, "model-truncated.vfm", refused("truncated")},
      {"ModelFlippedByte", Kind::model, "model-flipped-byte.vfm", refused("checksum mismatch")},
      {"ModelFutureVersion", Kind::model, "model-future-version.vfm", refused("unsupported format version 2")},
      {"ModelOtherArchitecture", Kind::model, "model-other-architecture.vfm",
       refused("holds 34 tensors, the cnn-bilstm network has 24")},
      {"ModelAbsurdShape", Kind::model, "model-absurd-shape.vfm",
       refused("unsupported model: feature frame_samples is 2000000000")},
      {"ModelHugeHeaderClaim", Kind::model, "model-huge-header-claim.vfm", refused("truncated")},
      {"ModelSparse16GiB", Kind::model, "model-sparse-16gib.vfm", refused("a voiceface model is at most 256 MiB")},
      {"ModelText", Kind::model, "model-text.vfm", refused("not a voiceface model")},
  };
}

std::vector<HostileCase> style_cases() {
  return {
      {"StyleBaseNumber", Kind::style, "style-base-number.json", refused("'base' must be a string")},
      {"StyleColoursString", Kind::style, "style-colours-string.json", refused("'colours' must be an object")},
      {"StyleProportionString", Kind::style, "style-proportion-string.json",
       refused("'proportions.eye_width' must be a number")},
      {"StyleEarsString", Kind::style, "style-ears-string.json", refused("'ears' must be true or false")},
      {"StyleArray", Kind::style, "style-array.json", refused("a style file is a JSON object")},
      {"StyleUnterminated", Kind::style, "style-unterminated.json", refused("invalid JSON")},
      {"StyleDeeplyNested", Kind::style, "style-deeply-nested.json", refused("a style file is a JSON object")},
      {"StyleSparse5GiB", Kind::style, "style-sparse-5gib.json", refused("a style file is at most 1024 KiB")},
  };
}

std::vector<MatrixRun> matrix(const std::vector<HostileCase>& cases) {
  std::vector<MatrixRun> runs;
  for (const auto& c : cases)
    for (Command command : commands_reading(c.kind)) runs.push_back({c, command});
  return runs;
}

std::string matrix_name(const ::testing::TestParamInfo<MatrixRun>& info) {
  return info.param.hostile.name + "_" + name_of(info.param.command);
}

INSTANTIATE_TEST_SUITE_P(Audio, Hostile, ::testing::ValuesIn(matrix(audio_cases())), matrix_name);
INSTANTIATE_TEST_SUITE_P(Track, Hostile, ::testing::ValuesIn(matrix(track_cases())), matrix_name);
INSTANTIATE_TEST_SUITE_P(Model, Hostile, ::testing::ValuesIn(matrix(model_cases())), matrix_name);
INSTANTIATE_TEST_SUITE_P(Style, Hostile, ::testing::ValuesIn(matrix(style_cases())), matrix_name);

// ---------------------------------------------------------------- names

// Runs `args` in `cwd` and expects success.
BoundedRun expect_success(const std::vector<std::string>& args, const fs::path& cwd = {}) {
  RunSpec spec;
  spec.args = voiceface_args(args);
  spec.cwd = cwd;
  const BoundedRun run = run_bounded(spec);
  expect_bounded(spec, run);
  EXPECT_EQ(run.exit_code, 0) << describe_run(spec, run);
  return run;
}

TEST(HostileNames, SpacesAndNonAsciiInInputsAndOutputs) {
  ScratchDir scratch;
  const fs::path out = scratch / "out dir ü";
  fs::create_directory(out);
  const std::string spaced = in_corpus("with space.wav"), unicode = in_corpus("ünïcödé 話.wav");
  const std::string track = in_corpus("speech.csv");
  expect_success({"render", "--audio", spaced, "--track", track, "-o", (out / "face ü.mp4").string(), "--size", "128x128"});
  expect_success({"make", unicode, "-o", (out / "話 face.mp4").string(), "--size", "128x128"});
  expect_success({"predict", spaced, "-o", (out / "track ü.csv").string()});
  expect_success({"compare", "--audio", unicode, "--track", "Label with spaces=" + track, "-o", (out / "cmp ü.mp4").string(),
                  "--size", "320x240"});
  expect_success({"make", spaced, unicode, "--out-dir", (out / "batch ü").string(), "--size", "128x128"});
  EXPECT_EQ(list_tree(out), (std::vector<std::string>{"batch ü/", "batch ü/with space.mp4", "batch ü/ünïcödé 話.mp4",
                                                       "cmp ü.mp4", "face ü.mp4", "track ü.csv", "話 face.mp4"}));
  EXPECT_TRUE(probe_mp4(out / "batch ü" / "ünïcödé 話.mp4").video());
}

// CLI11 reads a positional argument that starts with '-' as an option; `--` ends the
// options, and ./-x.wav is the same file without a dash in front. An option's value may
// start with '-' (docs/cli.md).
TEST(HostileNames, LeadingDash) {
  ScratchDir work;
  fs::copy_file(in_corpus("-dash.wav"), work / "-dash.wav");
  fs::copy_file(in_corpus("-dash.csv"), work / "-dash.csv");
  expect_success({"make", "-o", "made.mp4", "--size", "128x128", "--", "-dash.wav"}, work.path());
  expect_success({"make", "./-dash.wav", "-o", "-made.mp4", "--size", "128x128"}, work.path());
  expect_success({"predict", "-o", "-track.csv", "--", "-dash.wav"}, work.path());
  expect_success({"render", "--audio", "-dash.wav", "--track", "-dash.csv", "-o", "-face.mp4", "--size", "128x128"},
                 work.path());
  expect_success({"compare", "--audio=-dash.wav", "--track", "Dash=-dash.csv", "-o", "./-compare.mp4", "--size",
                  "320x240"}, work.path());
  EXPECT_EQ(list_tree(work.path()), (std::vector<std::string>{"-compare.mp4", "-dash.csv", "-dash.wav", "-face.mp4",
                                                              "-made.mp4", "-track.csv", "made.mp4"}));
  // Without them the name is an option CLI11 does not know: a command-line error.
  RunSpec bare;
  bare.args = voiceface_args({"make", "-dash.wav", "-o", "bare.mp4"});
  bare.cwd = work.path();
  const BoundedRun run = run_bounded(bare);
  EXPECT_EQ(run.exit_code, 2) << describe_run(bare, run);
  EXPECT_FALSE(fs::exists(work / "bare.mp4"));
}

// The 32-channel file in the other containers: MOV's PCM keeps every channel, WebM's Opus
// (1 to 8) gets the mono mix, as MP4's AAC does in the matrix above.
TEST(HostileFormats, ThirtyTwoChannelsInEveryContainer) {
  ScratchDir out;
  for (const auto& [name, channels] : {std::pair<std::string, int>{"face.mov", 32}, {"face.webm", 1}}) {
    RunSpec spec;
    spec.args = voiceface_args({"render", "--audio", in_corpus("audio-32-channels.wav"), "--track",
                                in_corpus("speech.csv"), "-o", (out / name).string(), "--size", "128x128"});
    const BoundedRun run = run_bounded(spec);
    expect_bounded(spec, run);
    ASSERT_EQ(run.exit_code, 0) << describe_run(spec, run);
    const Mp4Info info = probe_mp4(out / name);
    ASSERT_TRUE(info.audio()) << name;
    EXPECT_EQ(info.audio()->channels, channels) << name;
  }
  EXPECT_EQ(list_tree(out.path()), (std::vector<std::string>{"face.mov", "face.webm"}));
}

// ---------------------------------------------------------------- output directories

struct OutputRun {
  std::string name;  // the output the message must name
  std::vector<std::string> args;
};

// One run per command, writing into `dir`.
std::vector<OutputRun> runs_writing_into(const fs::path& dir) {
  const std::string speech = in_corpus("speech.wav"), track = in_corpus("speech.csv");
  const std::string video = (dir / "face.mp4").string();
  return {
      {video, {"render", "--audio", speech, "--track", track, "-o", video, "--size", "128x128"}},
      {(dir / "frames").string(), {"render", "--audio", speech, "--track", track, "--png-dir", (dir / "frames").string()}},
      {(dir / "sheet.png").string(),
       {"render", "--audio", speech, "--track", track, "--contact-sheet", (dir / "sheet.png").string()}},
      {video, {"make", speech, "-o", video, "--size", "128x128"}},
      {(dir / "track.csv").string(), {"predict", speech, "-o", (dir / "track.csv").string()}},
      {video, {"compare", "--audio", speech, "--track", "OpenFace=" + track, "-o", video, "--size", "320x240"}},
  };
}

// As root, permissions do not stop anyone writing: a file system mounted read-only does.
TEST(HostileOutputs, ReadOnlyDirectory) {
  ScratchDir scratch;
  const TmpfsMount ro(scratch / "ro", "size=1m,ro");
  if (!ro.mounted()) GTEST_SKIP() << ro.why();
  for (const auto& r : runs_writing_into(ro.path())) {
    RunSpec spec;
    spec.args = voiceface_args(r.args);
    const BoundedRun run = run_bounded(spec);
    expect_refused(spec, run, 4, ro.path().string(), "output directory is not writable", ro.path());
  }
  RunSpec batch;
  batch.args = voiceface_args({"make", in_corpus("speech.wav"), "--out-dir", (ro.path() / "clips").string()});
  expect_refused(batch, run_bounded(batch), 4, (ro.path() / "clips").string(), "Read-only file system", ro.path());
}

// A 1 MB tmpfs filled to the last byte: every write fails with ENOSPC.
TEST(HostileOutputs, FullFileSystem) {
  ScratchDir scratch;
  const TmpfsMount full(scratch / "full", "size=1m");
  if (!full.mounted()) GTEST_SKIP() << full.why();
  fill_file_system(full.path(), "filler");
  for (const auto& r : runs_writing_into(full.path())) {
    RunSpec spec;
    spec.args = voiceface_args(r.args);
    const BoundedRun run = run_bounded(spec);
    expect_bounded(spec, run);
    EXPECT_EQ(run.exit_code, 4) << describe_run(spec, run);
    EXPECT_NE(run.err.find(r.name + ": "), std::string::npos) << describe_run(spec, run);
    EXPECT_NE(run.err.find("No space left on device"), std::string::npos) << describe_run(spec, run);
    EXPECT_EQ(list_tree(full.path()), std::vector<std::string>{"filler"}) << describe_run(spec, run);
  }
}

// --overwrite on a full disk: the run fails and the file it was to replace is untouched.
TEST(HostileOutputs, FullFileSystemKeepsTheFileItWasToReplace) {
  ScratchDir scratch;
  const TmpfsMount full(scratch / "full", "size=1m");
  if (!full.mounted()) GTEST_SKIP() << full.why();
  const std::string old_video(20000, 'v'), old_track = "frame, timestamp\n1, 0.0\n";
  write_text(full.path() / "face.mp4", old_video);
  write_text(full.path() / "track.csv", old_track);
  fill_file_system(full.path(), "filler");
  const std::vector<std::vector<std::string>> runs = {
      {"render", "--audio", in_corpus("speech.wav"), "--track", in_corpus("speech.csv"), "-o",
       (full.path() / "face.mp4").string(), "--overwrite"},
      {"predict", in_corpus("speech.wav"), "-o", (full.path() / "track.csv").string(), "--overwrite"}};
  for (const auto& args : runs) {
    RunSpec spec;
    spec.args = voiceface_args(args);
    const BoundedRun run = run_bounded(spec);
    EXPECT_EQ(run.exit_code, 4) << describe_run(spec, run);
    EXPECT_NE(run.err.find("No space left on device"), std::string::npos) << describe_run(spec, run);
  }
  EXPECT_EQ(read_text(full.path() / "face.mp4"), old_video);
  EXPECT_EQ(read_text(full.path() / "track.csv"), old_track);
  EXPECT_EQ(list_tree(full.path()), (std::vector<std::string>{"face.mp4", "filler", "track.csv"}));
}

// predict -o - into a full disk (/dev/full): a failure, not a silent loss.
TEST(HostileOutputs, StdoutThatCannotBeWritten) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  RunSpec spec;
  spec.args = voiceface_args({"predict", in_corpus("speech.wav"), "-o", "-"});
  spec.stdout_file = "/dev/full";
  const BoundedRun run = run_bounded(spec);
  EXPECT_EQ(run.exit_code, 4) << describe_run(spec, run);
  EXPECT_NE(run.err.find("stdout: cannot write the track: No space left on device"), std::string::npos)
      << describe_run(spec, run);
}

// ---------------------------------------------------------------- output safety

// Everything under `root` with its bytes, to show a run changed nothing but its output.
std::map<std::string, std::string> snapshot(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& name : list_tree(root))
    files[name] = name.back() == '/' ? "" : read_text(root / name);
  return files;
}

// make names a batch output after the input's file name alone: no path in the input's
// name (.., absolute, dots) puts anything outside --out-dir.
TEST(HostileOutputSafety, InputNamesCannotLeadOutOfTheOutputDirectory) {
  ScratchDir root;
  fs::create_directories(root / "w" / "c");
  fs::create_directories(root / "w" / "x");
  fs::create_directories(root / "in");
  fs::copy_file(in_corpus("speech.wav"), root / "a b.wav");
  fs::copy_file(in_corpus("speech.wav"), root / "in" / "..wav");   // stem "."
  fs::copy_file(in_corpus("speech.wav"), root / "in" / "...wav");  // stem ".."
  const auto before = snapshot(root.path());
  expect_success({"make", "../x/../../a b.wav", (root / "in" / "..wav").string(), (root / "in" / "...wav").string(),
                  "--out-dir", "D", "--size", "128x128"},
                 root / "w" / "c");
  auto after = snapshot(root.path());
  std::vector<std::string> made;
  for (auto it = after.begin(); it != after.end();) {
    if (it->first.rfind("w/c/D/", 0) == 0) {
      made.push_back(it->first);
      it = after.erase(it);
    } else {
      ++it;
    }
  }
  EXPECT_EQ(made, (std::vector<std::string>{"w/c/D/", "w/c/D/...mp4", "w/c/D/..mp4", "w/c/D/a b.mp4"}));
  EXPECT_TRUE(after == before) << "something outside the output directory changed";
}

// Two inputs with one file name would write one output twice: refused before any work.
TEST(HostileOutputSafety, TwoInputsWithOneName) {
  ScratchDir root;
  fs::create_directories(root / "a");
  fs::create_directories(root / "b");
  fs::copy_file(in_corpus("speech.wav"), root / "a" / "take.wav");
  fs::copy_file(in_corpus("speech.mp3"), root / "b" / "take.mp3");
  RunSpec spec;
  spec.args = voiceface_args({"make", (root / "a" / "take.wav").string(), (root / "b" / "take.mp3").string(),
                              "--out-dir", (root / "D").string()});
  const BoundedRun run = run_bounded(spec);
  EXPECT_EQ(run.exit_code, 2) << describe_run(spec, run);
  EXPECT_NE(run.err.find("would both write " + (root / "D" / "take.mp4").string()), std::string::npos)
      << describe_run(spec, run);
  EXPECT_FALSE(fs::exists(root / "D"));
}

// An output that is one of the run's inputs is refused even with --overwrite.
TEST(HostileOutputSafety, OutputThatIsAnInput) {
  ScratchDir root;
  fs::copy_file(in_corpus("speech.mp4"), root / "clip.mp4");
  fs::copy_file(in_corpus("speech.wav"), root / "speech.wav");
  const auto before = snapshot(root.path());
  const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
      {(root / "clip.mp4").string(), {"make", (root / "clip.mp4").string(), "--out-dir", root.path().string(), "-y"}},
      {(root / "speech.wav").string(), {"predict", (root / "speech.wav").string(), "-o", (root / "speech.wav").string(), "-y"}},
      {(root / "." / "speech.wav").string(),
       {"render", "--audio", (root / "speech.wav").string(), "--track", in_corpus("speech.csv"), "--contact-sheet",
        (root / "." / "speech.wav").string(), "-y"}}};
  for (const auto& [culprit, args] : runs) {
    RunSpec spec;
    spec.args = voiceface_args(args);
    const BoundedRun run = run_bounded(spec);
    EXPECT_EQ(run.exit_code, 4) << describe_run(spec, run);
    EXPECT_NE(run.err.find(culprit + ": is also an input"), std::string::npos) << describe_run(spec, run);
  }
  EXPECT_TRUE(snapshot(root.path()) == before);
}

// Without --overwrite nothing that exists is replaced, whichever output it is: exit code
// 4 (a batch skips the input instead: exit 0), the file unchanged byte for byte, and
// nothing else left beside it.
TEST(HostileOutputSafety, ExistingOutputsAreKeptWithoutOverwrite) {
  const std::string speech = in_corpus("speech.wav"), track = in_corpus("speech.csv");
  const std::vector<std::string> render = {"render", "--audio", speech, "--track", track};
  struct Case {
    std::string existing;            // in the output directory D
    std::vector<std::string> args;   // "D/" stands for it
    int exit_code = 4;
  };
  const std::vector<Case> cases = {
      {"face.mp4", joined(render, {"-o", "D/face.mp4"})},
      {"sheet.png", joined(render, {"--contact-sheet", "D/sheet.png"})},
      {"frames/frame_000001.png", joined(render, {"--png-dir", "D/frames"})},
      {"face.mp4", {"make", speech, "-o", "D/face.mp4"}},
      {"saved.csv", {"make", speech, "-o", "D/face.mp4", "--save-track", "D/saved.csv"}},
      {"speech.mp4", {"make", speech, "--out-dir", "D/"}, 0},
      {"track.csv", {"predict", speech, "-o", "D/track.csv"}},
      {"compare.mp4", {"compare", "--audio", speech, "--track", "O=" + track, "-o", "D/compare.mp4"}},
  };
  for (const auto& c : cases) {
    ScratchDir out;
    const fs::path existing = out / c.existing;
    fs::create_directories(existing.parent_path());
    write_text(existing, "the user's own " + c.existing);
    const auto before = snapshot(out.path());
    RunSpec spec;
    for (const auto& a : c.args) spec.args.push_back(a.rfind("D/", 0) == 0 ? (out / a.substr(2)).string() : a);
    spec.args = voiceface_args(spec.args);
    const BoundedRun run = run_bounded(spec);
    EXPECT_EQ(run.exit_code, c.exit_code) << describe_run(spec, run);
    if (c.exit_code == 4) {
      EXPECT_NE(run.err.find("--overwrite"), std::string::npos) << describe_run(spec, run);
    }
    EXPECT_TRUE(snapshot(out.path()) == before) << describe_run(spec, run);
  }
}

// A dangling symbolic link is a name the user made: kept, like any existing output.
TEST(HostileOutputSafety, DanglingSymlinkIsAnExistingOutput) {
  ScratchDir out;
  fs::create_symlink("/nonexistent/voiceface-target", out / "face.mp4");
  RunSpec spec;
  spec.args = voiceface_args({"render", "--audio", in_corpus("speech.wav"), "--track", in_corpus("speech.csv"), "-o",
                              (out / "face.mp4").string()});
  const BoundedRun run = run_bounded(spec);
  EXPECT_EQ(run.exit_code, 4) << describe_run(spec, run);
  EXPECT_NE(run.err.find("already exists"), std::string::npos) << describe_run(spec, run);
  EXPECT_TRUE(fs::is_symlink(out / "face.mp4"));
  EXPECT_EQ(fs::read_symlink(out / "face.mp4"), "/nonexistent/voiceface-target");
  EXPECT_EQ(list_tree(out.path()), std::vector<std::string>{"face.mp4"});
}

// A file that appears at the target while the video is being made (after the check at
// the start) is not replaced either: the final rename refuses to.
TEST(HostileOutputSafety, OutputThatAppearsDuringTheRunIsKept) {
  ScratchDir out;
  RunSpec spec;
  // A whole take (3.4 s): seconds of encoding after the temporary file appears.
  spec.args = voiceface_args({"render", "--audio", ravdess_takes().front().audio.string(), "--track",
                              ravdess_takes().front().labels.string(), "-o", (out / "face.mp4").string()});
  BoundedBackgroundRun background(spec);
  bool planted = false;
  while (!planted && background.running()) {
    for (const auto& name : list_tree(out.path()))
      if (name.rfind(".face.", 0) == 0) planted = true;
    if (planted) write_text(out / "face.mp4", "written by someone else meanwhile");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const BoundedRun run = background.finish();
  ASSERT_TRUE(planted) << "the run ended before its temporary file was seen\n" << describe_run(spec, run);
  EXPECT_EQ(run.exit_code, 4) << describe_run(spec, run);
  EXPECT_NE(run.err.find((out / "face.mp4").string() + ": already exists"), std::string::npos) << describe_run(spec, run);
  EXPECT_EQ(read_text(out / "face.mp4"), "written by someone else meanwhile");
  EXPECT_EQ(list_tree(out.path()), std::vector<std::string>{"face.mp4"});
}

// Bad input with --overwrite: the run fails before it replaces anything.
TEST(HostileOutputSafety, FailedRunKeepsTheFileItWasToReplace) {
  ScratchDir out;
  write_text(out / "face.mp4", "an older video");
  write_text(out / "track.csv", "an older track");
  const std::vector<std::vector<std::string>> runs = {
      {"render", "--audio", in_corpus("audio-float-nan.wav"), "--track", in_corpus("speech.csv"), "-o",
       (out / "face.mp4").string(), "-y"},
      {"make", in_corpus("speech.wav"), "--model", in_corpus("model-flipped-byte.vfm"), "-o",
       (out / "face.mp4").string(), "-y"},
      {"predict", in_corpus("audio-cut-short.m4a"), "-o", (out / "track.csv").string(), "-y"}};
  for (const auto& args : runs) {
    RunSpec spec;
    spec.args = voiceface_args(args);
    const BoundedRun run = run_bounded(spec);
    EXPECT_EQ(run.exit_code, 3) << describe_run(spec, run);
  }
  EXPECT_EQ(read_text(out / "face.mp4"), "an older video");
  EXPECT_EQ(read_text(out / "track.csv"), "an older track");
  EXPECT_EQ(list_tree(out.path()), (std::vector<std::string>{"face.mp4", "track.csv"}));
}

}  // namespace
}  // namespace voiceface::testing
