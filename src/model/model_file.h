#pragma once
// A trained model: the network, what it was trained on, and how to undo its target
// normalization, in ONE self-describing file (".vfm").
//
// File layout (all integers little-endian, fixed width):
//   8 bytes   magic "VFMODEL\x1a"
//   u32       format version (kFormatVersion)
//   u64       header size H
//   u64       tensor payload size P
//   H bytes   JSON header: architecture, features, AU list, target normalization, info,
//             and the tensor table (name, shape, byte offset into the payload)
//   P bytes   tensors, float32 little-endian, in the table's order
//   u32       CRC-32 (IEEE) of every byte before it
// Loading checks magic, version, sizes, checksum, then that the tensor table matches the
// network the header describes, and reports any failure as InputError
// ("PATH: not a voiceface model", "PATH: truncated", "PATH: checksum mismatch",
// "PATH: unsupported format version N", ...), never a crash.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/atomic_output.h"
#include "model/network.h"

namespace voiceface::model {

constexpr std::uint32_t kFormatVersion = 1;
// Bounds on what load_model reads (InputError beyond them, before anything is allocated
// for it): the whole file, and its JSON header. The built-in model is 2.7 MB with a
// 44 KB header; the networks' sizes are bounded by validate(ModelSpec).
constexpr std::uintmax_t kMaxModelBytes = std::uintmax_t{256} << 20;
constexpr std::uint64_t kMaxHeaderBytes = std::uint64_t{16} << 20;

// Per AU, on the 0-5 scale: the network predicts (value - mean) / stddev.
struct TargetNormalization {
  std::vector<float> mean, stddev;
};

struct Model {
  ModelSpec spec;
  TargetNormalization targets;
  // Free-form provenance written by the trainer: data summary (actors, takes, frames),
  // training command, commit, validation metrics, licence note. Saved and loaded verbatim.
  nlohmann::json info = nlohmann::json::object();
  std::shared_ptr<AuNetworkImpl> network;
};

// A new model with a randomly initialized network and identity normalization
// (mean 0, stddev 1 per AU).
Model make_model(const ModelSpec& spec);

// Writes the model through AtomicOutput (OutputError if the target exists and overwrite
// is refuse, or it cannot be written). Throws UsageError if the model is inconsistent
// (normalization sizes differ from the AU count, no network).
void save_model(const Model& model, const std::filesystem::path& path,
                Overwrite overwrite = Overwrite::allow);
// The whole file in memory, as save_model writes it.
std::string serialize_model(const Model& model);

// InputError on a missing, corrupt, foreign or truncated file.
Model load_model(const std::filesystem::path& path);
// Parses bytes as serialize_model wrote them; `name` is used in messages.
Model parse_model(const std::string& bytes, const std::string& name);

// The model built into this binary (src/model/default/voiceface-default.vfm at build
// time). Throws InputError("no default model is built into this voiceface; pass --model
// FILE") when the build had no such file.
Model load_default_model();
bool has_default_model();

// Feature configuration <-> JSON, as stored in the header. Reading throws UsageError for
// a sample rate other than 16000, a size that is not a whole number (frame and hop
// lengths and coefficients from 1 to 16000, one second), or what FeatureConfig::validate
// refuses; nlohmann's exceptions for a missing key.
nlohmann::json to_json(const features::FeatureConfig& config);
features::FeatureConfig feature_config_from_json(const nlohmann::json& j);

}  // namespace voiceface::model
