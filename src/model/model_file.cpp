#include "model/model_file.h"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <algorithm>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "common/error.h"

namespace voiceface::model {
namespace {

constexpr char kMagic[8] = {'V', 'F', 'M', 'O', 'D', 'E', 'L', '\x1a'};
constexpr std::size_t kPreambleBytes = 8 + 4 + 8 + 8;  // magic, version, header size, payload size
constexpr std::size_t kChecksumBytes = 4;

// CRC-32 (IEEE 802.3, the zlib/PNG polynomial), table driven.
std::uint32_t crc32(const char* data, std::size_t size) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i)
    c = table[(c ^ static_cast<unsigned char>(data[i])) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// Little-endian fixed-width integers and floats, byte by byte, so the file is the same on
// every host whatever its byte order.
template <typename T>
void put_le(std::string& out, T value) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFFu));
}
template <typename T>
T get_le(const char* p) {
  T value = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) value |= static_cast<T>(static_cast<unsigned char>(p[i])) << (8 * i);
  return value;
}
static_assert(sizeof(float) == 4, "the model file stores IEEE float32");

// Every tensor the network's state consists of, in a fixed order.
std::vector<std::pair<std::string, torch::Tensor>> state_of(AuNetworkImpl& network) {
  std::vector<std::pair<std::string, torch::Tensor>> state;
  for (const auto& item : network.named_parameters(true)) state.emplace_back(item.key(), item.value());
  for (const auto& item : network.named_buffers(true)) state.emplace_back(item.key(), item.value());
  return state;
}

void check_consistent(const Model& model) {
  if (!model.network) throw UsageError("the model has no network");
  validate(model.spec);
  const std::size_t n = model.spec.aus.size();
  if (model.targets.mean.size() != n || model.targets.stddev.size() != n)
    throw UsageError("the model's target normalization has " + std::to_string(model.targets.mean.size()) +
                     " means and " + std::to_string(model.targets.stddev.size()) + " deviations for " +
                     std::to_string(n) + " AUs");
  if (model.network->spec().arch != model.spec.arch || model.network->spec().aus != model.spec.aus ||
      model.network->spec().features != model.spec.features)
    throw UsageError("the model's network was built for a different specification");
}

[[noreturn]] void fail(const std::string& name, const std::string& problem) {
  throw InputError(file_message(name, problem));
}

// A whole number from lo to hi (0 <= hi), else UsageError naming `what`. nlohmann's get<int>
// of a float such as 1e300 is an undefined conversion, and of a huge integer a silent wrap.
std::int64_t whole_number(const nlohmann::json& j, const std::string& what, std::int64_t lo, std::int64_t hi) {
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    if (v <= static_cast<std::uint64_t>(hi) && static_cast<std::int64_t>(v) >= lo) return static_cast<std::int64_t>(v);
  } else if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    if (v >= lo && v <= hi) return v;
  }
  throw UsageError(what + " is " + j.dump() + ", not a whole number from " + std::to_string(lo) + " to " +
                   std::to_string(hi));
}

// Frame and hop lengths a model may have: up to one second of the 16 kHz signal (ours are
// 256 and 128). The bound keeps a header from asking for a network of any size: an LSTM
// over 10^8 coefficients would want 400 GB of weights.
constexpr std::int64_t kMaxFeatureSamples = AnalysisSignal::kSampleRate;

}  // namespace

nlohmann::json to_json(const features::FeatureConfig& config) {
  return {{"sample_rate", AnalysisSignal::kSampleRate},
          {"frame_samples", config.frame_samples},
          {"hop_samples", config.hop_samples},
          {"coefficients", config.coefficients},
          {"window_ms", config.window_ms},
          {"window_frames", config.window_frames()},
          {"volume", "active-speech RMS scaled to " + std::to_string(features::kTargetRms)},
          {"lag0", "max(0, 1 + log10(r0/E_ref + 1e-5)/5)"},
          {"lags", "r[k] / (r0 + 1e-5 E_ref)"},
          {"padding", "zero rows (silence) past the file's ends"}};
}

features::FeatureConfig feature_config_from_json(const nlohmann::json& j) {
  const nlohmann::json& rate = j.at("sample_rate");
  if (!rate.is_number_integer() || rate.get<std::int64_t>() != AnalysisSignal::kSampleRate)
    throw UsageError("features at " + rate.dump() + " Hz are not supported (16000)");
  const auto field = [&](const char* key, std::int64_t hi) {
    return static_cast<int>(whole_number(j.at(key), std::string("feature ") + key, 1, hi));
  };
  features::FeatureConfig config;
  config.frame_samples = field("frame_samples", kMaxFeatureSamples);
  config.hop_samples = field("hop_samples", kMaxFeatureSamples);
  config.coefficients = field("coefficients", kMaxFeatureSamples);
  config.window_ms = field("window_ms", std::numeric_limits<int>::max());
  config.validate();
  return config;
}

Model make_model(const ModelSpec& spec) {
  Model model;
  model.spec = spec;
  model.network = make_network(spec);
  model.targets.mean.assign(spec.aus.size(), 0.0f);
  model.targets.stddev.assign(spec.aus.size(), 1.0f);
  return model;
}

std::string serialize_model(const Model& model) {
  check_consistent(model);
  const auto state = state_of(*model.network);

  nlohmann::json table = nlohmann::json::array();
  std::uint64_t offset = 0;
  for (const auto& [name, tensor] : state) {
    table.push_back({{"name", name}, {"shape", tensor.sizes().vec()}, {"offset", offset}});
    offset += static_cast<std::uint64_t>(tensor.numel()) * 4;
  }
  const nlohmann::json header = {{"format", "voiceface-model"},
                                 {"architecture", to_string(model.spec.arch)},
                                 {"features", to_json(model.spec.features)},
                                 {"aus", model.spec.aus},
                                 {"targets", {{"mean", model.targets.mean}, {"stddev", model.targets.stddev}}},
                                 {"info", model.info},
                                 {"tensors", table}};
  const std::string header_text = header.dump(1);

  std::string out(kMagic, sizeof(kMagic));
  put_le<std::uint32_t>(out, kFormatVersion);
  put_le<std::uint64_t>(out, header_text.size());
  put_le<std::uint64_t>(out, offset);
  out += header_text;
  out.reserve(out.size() + offset + kChecksumBytes);
  for (const auto& [name, tensor] : state) {
    const torch::Tensor values = tensor.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    const float* p = values.data_ptr<float>();
    for (std::int64_t i = 0; i < values.numel(); ++i) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, p + i, 4);
      put_le<std::uint32_t>(out, bits);
    }
  }
  put_le<std::uint32_t>(out, crc32(out.data(), out.size()));
  return out;
}

void save_model(const Model& model, const std::filesystem::path& path, Overwrite overwrite) {
  const std::string bytes = serialize_model(model);
  AtomicOutput output(path, overwrite);
  {
    std::ofstream file(output.temp_path(), std::ios::binary | std::ios::trunc);
    if (!file) throw OutputError(file_message(path.string(), "cannot create the model file"));
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    file.close();
    if (!file) throw OutputError(file_message(path.string(), "cannot write the model file (disk full?)"));
  }
  output.commit();
}

Model parse_model(const std::string& bytes, const std::string& name) {
  if (bytes.empty()) fail(name, "not a voiceface model (empty file)");
  const std::size_t magic_bytes = std::min(bytes.size(), sizeof(kMagic));
  if (std::memcmp(bytes.data(), kMagic, magic_bytes) != 0) fail(name, "not a voiceface model");
  if (bytes.size() < kPreambleBytes) fail(name, "truncated");
  const char* p = bytes.data() + sizeof(kMagic);
  const auto version = get_le<std::uint32_t>(p);
  if (version != kFormatVersion)
    fail(name, "unsupported format version " + std::to_string(version) + " (this voiceface reads version " +
                   std::to_string(kFormatVersion) + ")");
  const auto header_size = get_le<std::uint64_t>(p + 4);
  const auto payload_size = get_le<std::uint64_t>(p + 12);
  // The default model's header is 44 KB; parsing JSON costs several times its size.
  if (header_size > kMaxHeaderBytes && header_size <= bytes.size())
    fail(name, "header of " + std::to_string(header_size) + " bytes (at most " + std::to_string(kMaxHeaderBytes) +
                   "): not a voiceface model, or damaged");
  // Compare without overflow: each size is checked against what is left.
  const std::uint64_t available = bytes.size() - kPreambleBytes;
  if (header_size > available || payload_size > available - header_size ||
      kChecksumBytes > available - header_size - payload_size)
    fail(name, "truncated");
  const std::size_t body = kPreambleBytes + header_size + payload_size;
  if (bytes.size() != body + kChecksumBytes)
    fail(name, std::to_string(bytes.size() - body - kChecksumBytes) + " unexpected bytes after the model");
  if (crc32(bytes.data(), body) != get_le<std::uint32_t>(bytes.data() + body)) fail(name, "checksum mismatch");

  Model model;
  nlohmann::json table;
  try {
    const nlohmann::json header = nlohmann::json::parse(bytes.begin() + kPreambleBytes,
                                                        bytes.begin() + static_cast<std::ptrdiff_t>(kPreambleBytes + header_size));
    if (header.at("format").get<std::string>() != "voiceface-model") fail(name, "not a voiceface model");
    model.spec.arch = parse_architecture(header.at("architecture").get<std::string>());
    model.spec.features = feature_config_from_json(header.at("features"));
    model.spec.aus = header.at("aus").get<std::vector<std::string>>();
    model.targets.mean = header.at("targets").at("mean").get<std::vector<float>>();
    model.targets.stddev = header.at("targets").at("stddev").get<std::vector<float>>();
    model.info = header.value("info", nlohmann::json::object());
    table = header.at("tensors");
    model.network = make_network(model.spec);
    check_consistent(model);
  } catch (const nlohmann::json::exception& e) {
    fail(name, std::string("corrupt model header: ") + e.what());
  } catch (const UsageError& e) {
    fail(name, std::string("unsupported model: ") + e.what());
  }
  for (std::size_t i = 0; i < model.targets.stddev.size(); ++i)
    if (!std::isfinite(model.targets.mean[i]) || !(model.targets.stddev[i] > 0.0f) ||
        !std::isfinite(model.targets.stddev[i]))
      fail(name, "corrupt target normalization for " + model.spec.aus[i]);

  const auto state = state_of(*model.network);
  if (!table.is_array() || table.size() != state.size())
    fail(name, "holds " + std::to_string(table.size()) + " tensors, the " + to_string(model.spec.arch) +
                   " network has " + std::to_string(state.size()));
  const char* payload = bytes.data() + kPreambleBytes + header_size;
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < state.size(); ++i) {
    const auto& [expected_name, tensor] = state[i];
    try {
      const auto& entry = table[i];
      const auto stored_name = entry.at("name").get<std::string>();
      std::vector<std::int64_t> shape;
      for (const auto& size : entry.at("shape").get_ref<const nlohmann::json::array_t&>())
        shape.push_back(whole_number(size, "a tensor size", 0, std::numeric_limits<std::int64_t>::max()));
      const auto offset = static_cast<std::uint64_t>(
          whole_number(entry.at("offset"), "a tensor offset", 0, std::numeric_limits<std::int64_t>::max()));
      if (stored_name != expected_name || shape != tensor.sizes().vec())
        fail(name, "tensor " + std::to_string(i) + " is " + stored_name + " " + nlohmann::json(shape).dump() +
                       ", the network expects " + expected_name + " " + nlohmann::json(tensor.sizes().vec()).dump());
      const auto count = static_cast<std::uint64_t>(tensor.numel());
      if (offset > payload_size || count * 4 > payload_size - offset) fail(name, "tensor " + stored_name + " lies outside the file");
      std::vector<float> values(count);
      for (std::uint64_t k = 0; k < count; ++k) {
        const auto bits = get_le<std::uint32_t>(payload + offset + 4 * k);
        std::memcpy(&values[k], &bits, 4);
        if (!std::isfinite(values[k])) fail(name, "tensor " + stored_name + " holds a non-finite value");
      }
      tensor.copy_(torch::from_blob(values.data(), tensor.sizes(), torch::kFloat32));
    } catch (const nlohmann::json::exception& e) {
      fail(name, std::string("corrupt tensor table: ") + e.what());
    } catch (const UsageError& e) {
      fail(name, std::string("corrupt tensor table: ") + e.what());
    }
  }
  return model;
}

Model load_model(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path.string(), "is a directory, not a model file");
  // The file is read into memory whole, so its size is checked first.
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxModelBytes)
    fail(path.string(), "is " + std::to_string(size) + " bytes; a voiceface model is at most " +
                            std::to_string(kMaxModelBytes >> 20) + " MiB (the built-in one is 3 MB)");
  std::ifstream file(path, std::ios::binary);
  if (!file) fail(path.string(), std::string("cannot open the model file: ") + std::strerror(errno));
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) fail(path.string(), "cannot read the model file");
  return parse_model(bytes, path.string());
}

}  // namespace voiceface::model
