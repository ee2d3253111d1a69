#include "train/batch.h"

#include "model/predictor.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace voiceface::train {

std::vector<FrameRef> valid_pairs(const Dataset& data, const std::vector<std::size_t>& takes) {
  std::vector<FrameRef> refs;
  for (std::size_t t : takes) {
    const Take& take = data.takes.at(t);
    for (std::int64_t n = 0; n + 1 < take.frames(); ++n)
      if (take.labels.valid(n) && take.labels.valid(n + 1))
        refs.push_back({static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(n)});
  }
  return refs;
}

std::vector<FrameRef> epoch_pairs(const Dataset& data, const std::vector<std::size_t>& takes, std::mt19937& rng) {
  std::vector<FrameRef> refs;
  for (std::size_t t : takes) {
    const Take& take = data.takes.at(t);
    // rng() itself rather than a distribution: its sequence is fixed by the standard, so
    // the same seed gives the same pairs with any standard library.
    std::int64_t n = static_cast<std::int64_t>(rng() & 1u);
    while (n + 1 < take.frames()) {
      if (take.labels.valid(n) && take.labels.valid(n + 1)) {
        refs.push_back({static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(n)});
        n += 2;
      } else {
        n += 1;
      }
    }
  }
  return refs;
}

std::vector<FrameRef> valid_frames(const Dataset& data, const std::vector<std::size_t>& takes) {
  std::vector<FrameRef> refs;
  for (std::size_t t : takes) {
    const Take& take = data.takes.at(t);
    for (std::int64_t n = 0; n < take.frames(); ++n)
      if (take.labels.valid(n)) refs.push_back({static_cast<std::uint32_t>(t), static_cast<std::uint32_t>(n)});
  }
  return refs;
}

BatchAssembler::BatchAssembler(const Dataset& data, const features::FeatureConfig& config, std::vector<float> mean,
                               std::vector<float> stddev)
    : data_(data), config_(config), mean_(std::move(mean)), stddev_(std::move(stddev)),
      window_frames_(config.window_frames()) {
  if (mean_.size() != data.aus.size() || stddev_.size() != data.aus.size())
    throw std::invalid_argument("BatchAssembler: normalization does not match the AU count");
  if (config.coefficients != data.features.coefficients || config.frame_samples != data.features.frame_samples ||
      config.hop_samples != data.features.hop_samples)
    throw std::invalid_argument("BatchAssembler: window configuration differs from the data's features");
  std::int64_t total = 0;
  take_offset_.reserve(data.takes.size());
  for (const Take& take : data.takes) {
    take_offset_.push_back(total);
    total += take.features.count;
  }
  stamp_.assign(static_cast<std::size_t>(total), -1);
  row_.assign(static_cast<std::size_t>(total), 0);
}

BatchAssembler::Batch BatchAssembler::assemble_list(const std::vector<FrameRef>& refs) {
  const std::int64_t k = config_.coefficients;
  const std::int64_t t_frames = window_frames_;
  const auto m = static_cast<std::int64_t>(refs.size());
  const auto n_aus = static_cast<std::int64_t>(data_.aus.size());
  // A new stamp per batch marks which global frames this batch has placed already, so
  // deduplication needs no hashing and no clearing.
  if (++batch_number_ == INT32_MAX) {
    std::fill(stamp_.begin(), stamp_.end(), -1);
    batch_number_ = 0;
  }

  Batch batch;
  batch.windows = m;
  batch.index = torch::empty({m * t_frames}, torch::kInt64);
  batch.targets = torch::empty({m, n_aus}, torch::kFloat32);
  std::int64_t* index = batch.index.data_ptr<std::int64_t>();
  float* targets = batch.targets.data_ptr<float>();

  // First pass: rows and indices; at most M * T distinct frames plus the padding row.
  std::vector<const float*> sources;
  sources.reserve(static_cast<std::size_t>(m * t_frames));
  for (std::int64_t w = 0; w < m; ++w) {
    const FrameRef ref = refs[static_cast<std::size_t>(w)];
    const Take& take = data_.takes[ref.take];
    const std::int64_t start = features::window_start(take.frame_time(ref.frame), config_);
    const std::int64_t offset = take_offset_[ref.take];
    for (std::int64_t i = 0; i < t_frames; ++i) {
      const std::int64_t frame = start + i;
      std::int64_t row = 0;  // padding
      if (frame >= 0 && frame < take.features.count) {
        const auto id = static_cast<std::size_t>(offset + frame);
        if (stamp_[id] != batch_number_) {
          stamp_[id] = batch_number_;
          sources.push_back(take.features.row(frame));
          row_[id] = static_cast<std::int32_t>(sources.size());  // row 0 is the padding row
        }
        row = row_[id];
      }
      index[w * t_frames + i] = row;
    }
    for (std::int64_t a = 0; a < n_aus; ++a)
      targets[w * n_aus + a] =
          (take.labels.value(ref.frame, static_cast<std::size_t>(a)) - mean_[static_cast<std::size_t>(a)]) /
          stddev_[static_cast<std::size_t>(a)];
  }

  batch.frames = torch::empty({static_cast<std::int64_t>(sources.size()) + 1, k}, torch::kFloat32);
  float* rows = batch.frames.data_ptr<float>();
  const auto row_bytes = static_cast<std::size_t>(k) * sizeof(float);
  std::memset(rows, 0, row_bytes);
  for (std::size_t r = 0; r < sources.size(); ++r) std::memcpy(rows + (r + 1) * static_cast<std::size_t>(k), sources[r], row_bytes);
  return batch;
}

BatchAssembler::Batch BatchAssembler::assemble_pairs(const FrameRef* refs, std::size_t count) {
  std::vector<FrameRef> list(2 * count);
  for (std::size_t i = 0; i < count; ++i) {
    list[i] = refs[i];
    list[count + i] = {refs[i].take, refs[i].frame + 1};
  }
  return assemble_list(list);
}

torch::Tensor BatchAssembler::predict(model::AuNetworkImpl& network, const Batch& batch) {
  const torch::Tensor per_frame = network.frame_stage(batch.frames);  // [U + 1, C]
  const std::int64_t t_frames = batch.index.size(0) / std::max<std::int64_t>(batch.windows, 1);
  const torch::Tensor windows =
      per_frame.index_select(0, batch.index).view({batch.windows, t_frames, per_frame.size(1)});
  return network.window_stage(windows);
}

BatchAssembler::SequenceBatch BatchAssembler::assemble_takes(const std::size_t* takes, std::size_t count) const {
  const std::int64_t k = config_.coefficients;
  const std::int64_t margin = model::kSequenceMarginFrames;
  const auto n_aus = static_cast<std::int64_t>(data_.aus.size());
  SequenceBatch batch;
  batch.takes = static_cast<std::int64_t>(count);
  for (std::size_t i = 0; i < count; ++i)
    batch.length = std::max(batch.length, data_.takes.at(takes[i]).features.count + 2 * margin);
  batch.frames = torch::zeros({batch.takes * batch.length, k});
  float* rows = batch.frames.data_ptr<float>();

  std::vector<std::int64_t> lower[2], upper[2];
  std::vector<float> weight[2], targets[2];
  for (std::size_t i = 0; i < count; ++i) {
    const Take& take = data_.takes[takes[i]];
    const std::int64_t base = static_cast<std::int64_t>(i) * batch.length;  // row of audio frame -margin
    std::memcpy(rows + (base + margin) * k, take.features.values.data(),
                static_cast<std::size_t>(take.features.count * k) * sizeof(float));
    for (std::int64_t n = 0; n + 1 < take.frames(); ++n) {
      if (!take.labels.valid(n) || !take.labels.valid(n + 1)) continue;
      for (int side = 0; side < 2; ++side) {
        const std::int64_t frame = n + side;
        const model::SequencePosition at = model::sequence_position(take.frame_time(frame), config_, take.features.count);
        lower[side].push_back(base + margin + at.frame);
        upper[side].push_back(base + margin + at.next_frame);
        weight[side].push_back(static_cast<float>(at.weight));
        for (std::int64_t a = 0; a < n_aus; ++a)
          targets[side].push_back((take.labels.value(frame, static_cast<std::size_t>(a)) - mean_[static_cast<std::size_t>(a)]) /
                                  stddev_[static_cast<std::size_t>(a)]);
      }
    }
  }
  batch.pairs = static_cast<std::int64_t>(lower[0].size());
  auto joined = [](std::vector<std::int64_t>& first, const std::vector<std::int64_t>& second) {
    first.insert(first.end(), second.begin(), second.end());
    return torch::tensor(first, torch::kInt64);
  };
  batch.lower = joined(lower[0], lower[1]);
  batch.upper = joined(upper[0], upper[1]);
  weight[0].insert(weight[0].end(), weight[1].begin(), weight[1].end());
  batch.weight = torch::tensor(weight[0]).view({2 * batch.pairs, 1});
  targets[0].insert(targets[0].end(), targets[1].begin(), targets[1].end());
  batch.targets = torch::tensor(targets[0]).view({2 * batch.pairs, n_aus});
  return batch;
}

torch::Tensor BatchAssembler::predict(model::AuNetworkImpl& network, const SequenceBatch& batch) {
  const torch::Tensor per_frame = network.frame_stage(batch.frames);
  const torch::Tensor out =
      network.sequence_stage(per_frame.view({batch.takes, batch.length, per_frame.size(1)})).reshape({batch.takes * batch.length, -1});
  return out.index_select(0, batch.lower) * (1 - batch.weight) + out.index_select(0, batch.upper) * batch.weight;
}

torch::Tensor BatchAssembler::windows(const FrameRef* refs, std::size_t count) const {
  const std::int64_t k = config_.coefficients;
  torch::Tensor out = torch::empty({static_cast<std::int64_t>(count), 1, window_frames_, k}, torch::kFloat32);
  float* dst = out.data_ptr<float>();
  for (std::size_t i = 0; i < count; ++i) {
    const Take& take = data_.takes[refs[i].take];
    const std::int64_t start = features::window_start(take.frame_time(refs[i].frame), config_);
    float* window = dst + static_cast<std::int64_t>(i) * window_frames_ * k;
    if (take.features.config.window_frames() == window_frames_) {
      features::copy_window(take.features, start, window);
    } else {
      // copy_window cuts the window its frames' config names; this checking path may
      // copy the frames to give it another.
      features::AutocorrelationFrames frames = take.features;
      frames.config = config_;
      features::copy_window(frames, start, window);
    }
  }
  return out;
}

}  // namespace voiceface::train
