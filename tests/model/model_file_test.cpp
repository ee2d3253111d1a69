// The model file: save -> load round trip, and every way a file can be wrong giving an
// InputError with the file name and the problem, never a crash.
#include "model/model_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "common/error.h"
#include "support/test_support.h"

namespace voiceface::model {
namespace {

using voiceface::testing::ScratchDir;

Model random_model(Architecture arch, int window_ms = 520) {
  torch::manual_seed(11);
  ModelSpec spec;
  spec.arch = arch;
  spec.features.window_ms = window_ms;
  spec.aus = {"AU06", "AU12", "AU25", "AU26"};
  Model m = make_model(spec);
  m.targets.mean = {0.8f, 1.1f, 0.6f, 0.4f};
  m.targets.stddev = {0.5f, 0.7f, 0.9f, 0.3f};
  m.info = {{"training", {{"command", "voiceface train --data x"}, {"commit", "abc123"}}},
            {"validation", {{"AU26", {{"ccc", 0.61}}}}},
            {"licence", "RAVDESS CC BY-NC-SA 4.0"}};
  return m;
}

std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_bytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The message load_model gives for the file, or "" when it loads.
std::string load_error(const std::filesystem::path& p) {
  try {
    load_model(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ModelFile, SaveLoadGivesIdenticalOutputs) {
  ScratchDir dir;
  for (const Architecture arch : all_architectures()) {
    for (const int window_ms : {520, 1040}) {
      const Model m = random_model(arch, window_ms);
      const auto path = dir / (to_string(arch) + std::to_string(window_ms) + ".vfm");
      save_model(m, path);
      const Model back = load_model(path);
      EXPECT_EQ(back.spec.arch, arch);
      EXPECT_EQ(back.spec.features, m.spec.features);
      EXPECT_EQ(back.spec.aus, m.spec.aus);
      EXPECT_EQ(back.targets.mean, m.targets.mean);
      EXPECT_EQ(back.targets.stddev, m.targets.stddev);
      EXPECT_EQ(back.info, m.info);

      torch::NoGradGuard no_grad;
      m.network->eval();
      back.network->eval();
      const auto x = torch::rand({4, 1, m.network->window_frames(), 32});
      EXPECT_TRUE(torch::equal(m.network->forward(x), back.network->forward(x))) << to_string(arch);
      // Saving what was loaded gives the same bytes.
      EXPECT_EQ(serialize_model(back), read_bytes(path));
    }
  }
}

TEST(ModelFile, SaveIsAtomicAndRespectsOverwrite) {
  ScratchDir dir;
  const Model m = random_model(Architecture::lstm);
  const auto path = dir / "m.vfm";
  save_model(m, path, Overwrite::refuse);
  EXPECT_THROW(save_model(m, path, Overwrite::refuse), OutputError);
  save_model(m, path);  // allow is the default
  EXPECT_THROW(save_model(m, dir / "missing-dir" / "m.vfm"), OutputError);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);  // no temporaries left behind
  Model broken = m;
  broken.targets.mean.pop_back();
  EXPECT_THROW(save_model(broken, dir / "broken.vfm"), UsageError);
}

TEST(ModelFile, TruncatedFilesAreReported) {
  ScratchDir dir;
  const auto good = dir / "good.vfm";
  save_model(random_model(Architecture::cnn_lstm), good);
  const std::string bytes = read_bytes(good);
  const auto cut = dir / "cut.vfm";
  for (const std::size_t size : {std::size_t{3}, std::size_t{8}, std::size_t{20}, std::size_t{200},
                                 bytes.size() / 2, bytes.size() - 5, bytes.size() - 1}) {
    write_bytes(cut, bytes.substr(0, size));
    const std::string error = load_error(cut);
    EXPECT_TRUE(contains(error, cut.string() + ": truncated")) << size << ": " << error;
  }
  write_bytes(cut, bytes + "extra");
  EXPECT_TRUE(contains(load_error(cut), cut.string() + ": ")) << load_error(cut);
}

TEST(ModelFile, FlippedBytesAreCaughtByTheChecksum) {
  ScratchDir dir;
  const auto good = dir / "good.vfm";
  save_model(random_model(Architecture::cnn_bilstm), good);
  const std::string bytes = read_bytes(good);
  const auto bad = dir / "bad.vfm";
  // In the header JSON, in the tensors, and in the checksum itself.
  for (const std::size_t at : {std::size_t{40}, std::size_t{300}, bytes.size() / 2, bytes.size() - 100,
                               bytes.size() - 2}) {
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x10);
    write_bytes(bad, flipped);
    EXPECT_EQ(load_error(bad), bad.string() + ": checksum mismatch") << "byte " << at;
  }
}

TEST(ModelFile, ForeignFilesAreNotModels) {
  ScratchDir dir;
  const auto empty = dir / "empty.vfm";
  write_bytes(empty, "");
  EXPECT_TRUE(contains(load_error(empty), empty.string() + ": not a voiceface model")) << load_error(empty);

  std::mt19937 rng(5);
  std::string noise(5000, '\0');
  for (auto& c : noise) c = static_cast<char>(rng());
  const auto random = dir / "random.vfm";
  write_bytes(random, noise);
  EXPECT_EQ(load_error(random), random.string() + ": not a voiceface model");

  // A real PNG, renamed.
  const auto png = dir / "image.png";
  const auto r = voiceface::testing::run_program(
      "ffmpeg", {"-v", "error", "-f", "lavfi", "-i", "color=red:s=32x32", "-frames:v", "1", png.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto renamed = dir / "image.vfm";
  std::filesystem::rename(png, renamed);
  EXPECT_EQ(read_bytes(renamed).substr(1, 3), "PNG");
  EXPECT_EQ(load_error(renamed), renamed.string() + ": not a voiceface model");

  const auto text = dir / "notes.vfm";
  write_bytes(text, "VFMODEL but just text\n");
  EXPECT_TRUE(contains(load_error(text), text.string() + ": not a voiceface model")) << load_error(text);

  EXPECT_TRUE(contains(load_error(dir / "absent.vfm"), "absent.vfm: cannot open")) << load_error(dir / "absent.vfm");
  EXPECT_TRUE(contains(load_error(dir.path()), "is a directory"));
}

// CRC-32 (IEEE) appended, as the file format ends.
std::string with_crc(std::string body) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : body) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  c ^= 0xFFFFFFFFu;
  for (int i = 0; i < 4; ++i) body.push_back(static_cast<char>((c >> (8 * i)) & 0xFFu));
  return body;
}

std::uint64_t u64_at(const std::string& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}

// Rebuilds a valid file with its JSON header replaced by `header_text` and a correct
// checksum, so that the checks behind the checksum are reached.
std::string with_header(const std::string& file, const std::string& header_text) {
  const std::uint64_t header_size = u64_at(file, 12), payload_size = u64_at(file, 20);
  std::string out = file.substr(0, 12);
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((header_text.size() >> (8 * i)) & 0xFFu));
  out += file.substr(20, 8);
  out += header_text;
  out += file.substr(28 + header_size, payload_size);
  return with_crc(out);
}

nlohmann::json header_of(const std::string& file) {
  return nlohmann::json::parse(file.substr(28, u64_at(file, 12)));
}

TEST(ModelFile, VersionAndContentChecks) {
  ScratchDir dir;
  const auto good = dir / "good.vfm";
  save_model(random_model(Architecture::lstm), good);
  const std::string bytes = read_bytes(good);
  ASSERT_EQ(with_crc(bytes.substr(0, bytes.size() - 4)), bytes);  // the test's CRC is the file's
  ASSERT_EQ(with_header(bytes, header_of(bytes).dump(1)), bytes);
  const auto path = dir / "edited.vfm";

  std::string v2 = bytes.substr(0, bytes.size() - 4);
  v2[8] = 2;
  write_bytes(path, with_crc(v2));
  EXPECT_TRUE(contains(load_error(path), path.string() + ": unsupported format version 2")) << load_error(path);

  nlohmann::json header = header_of(bytes);
  header["architecture"] = "transformer";
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "unknown architecture")) << load_error(path);

  write_bytes(path, with_header(bytes, "{\"format\": \"voiceface-model\", "));
  EXPECT_TRUE(contains(load_error(path), "corrupt model header")) << load_error(path);

  header = header_of(bytes);
  header.erase("aus");
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "corrupt model header")) << load_error(path);

  header = header_of(bytes);
  header["targets"]["stddev"][1] = 0.0;
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "corrupt target normalization for AU12")) << load_error(path);

  header = header_of(bytes);
  header["targets"]["mean"] = nlohmann::json::array({1.0});
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "unsupported model")) << load_error(path);

  // Tensors that do not fit the architecture the header names.
  header = header_of(bytes);
  header["tensors"][0]["shape"] = nlohmann::json::array({1024, 31});
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "the network expects")) << load_error(path);

  header = header_of(bytes);
  header["tensors"].erase(header["tensors"].size() - 1);
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "tensors, the lstm network has")) << load_error(path);

  header = header_of(bytes);
  header["tensors"][2]["offset"] = 1u << 30;
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), "lies outside the file")) << load_error(path);

  header = header_of(bytes);
  header["architecture"] = "cnn";  // cnn's header over lstm's weights
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_TRUE(contains(load_error(path), path.string() + ": ")) << load_error(path);
  EXPECT_FALSE(load_error(path).empty());

  header = header_of(bytes);
  header["format"] = "something-else";
  write_bytes(path, with_header(bytes, header.dump()));
  EXPECT_EQ(load_error(path), path.string() + ": not a voiceface model");
}

TEST(DefaultModel, LoadsOrExplainsItsAbsence) {
  if (has_default_model()) {
    const Model m = load_default_model();
    EXPECT_EQ(m.spec.aus, (std::vector<std::string>{"AU06", "AU12", "AU25", "AU26"}));
    EXPECT_TRUE(m.info.contains("licence")) << m.info.dump();
    // What is built in is the committed file, byte for byte (the build tracks the file).
    EXPECT_EQ(serialize_model(m),
              read_bytes(voiceface::testing::source_dir() / "src/model/default/voiceface-default.vfm"));
  } else {
    try {
      load_default_model();
      FAIL() << "no exception";
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(), "no default model is built into this voiceface; pass --model FILE");
    }
  }
}

}  // namespace
}  // namespace voiceface::model
