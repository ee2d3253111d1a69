#include "train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <numeric>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include <malloc.h>

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>

#include "common/atomic_output.h"
#include "common/error.h"
#include "train/augment.h"
#include "train/batch.h"
#include "train/dataset.h"
#include "train/evaluate.h"
#include "train/losses.h"
#include "train/metrics.h"
#include "train/validation.h"

namespace voiceface::train {
namespace fs = std::filesystem;

const char* const kRavdessLicenceNote =
    "Trained on RAVDESS (S. R. Livingstone and F. A. Russo, PLoS ONE 13(5): e0196391, 2018), licensed "
    "CC BY-NC-SA 4.0: this model inherits its terms (attribution, non-commercial use only, share alike). "
    "The AU labels were measured with OpenFace 2 (T. Baltrusaitis et al.), licensed for academic, "
    "non-commercial use.";

namespace {

using Clock = std::chrono::steady_clock;

void set_threads(int threads) {
  if (threads < 0) throw UsageError("the thread count must be 0 (all cores) or positive, not " + std::to_string(threads));
  const int n = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(n);
}

std::string read_first_line(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\n')) line.pop_back();
  return line;
}

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

// JSON has no NaN; undefined values are null.
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json to_json(const EpochRecord& r) {
  return {{"epoch", r.epoch},
          {"train_position", finite_or_null(r.train_position)},
          {"train_motion", finite_or_null(r.train_motion)},
          {"train_position_au", finite_or_null(r.train_position_au)},
          {"train_motion_au", finite_or_null(r.train_motion_au)},
          {"val_position", finite_or_null(r.val_position)},
          {"val_motion", finite_or_null(r.val_motion)},
          {"val_position_au", finite_or_null(r.val_position_au)},
          {"val_motion_au", finite_or_null(r.val_motion_au)},
          {"score", finite_or_null(r.score)},
          {"seconds", r.seconds},
          {"best", r.best}};
}

double number_or_nan(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

EpochRecord epoch_from_json(const nlohmann::json& j) {
  EpochRecord r;
  r.epoch = j.at("epoch").get<int>();
  r.train_position = number_or_nan(j.at("train_position"));
  r.train_motion = number_or_nan(j.at("train_motion"));
  r.train_position_au = number_or_nan(j.at("train_position_au"));
  r.train_motion_au = number_or_nan(j.at("train_motion_au"));
  r.val_position = number_or_nan(j.at("val_position"));
  r.val_motion = number_or_nan(j.at("val_motion"));
  r.val_position_au = number_or_nan(j.at("val_position_au"));
  r.val_motion_au = number_or_nan(j.at("val_motion_au"));
  r.score = number_or_nan(j.at("score"));
  r.seconds = number_or_nan(j.at("seconds"));
  r.best = j.at("best").get<bool>();
  return r;
}


void write_log(const fs::path& path, const std::vector<EpochRecord>& epochs) {
  AtomicOutput out(path, Overwrite::allow);
  {
    std::ofstream file(out.temp_path());
    file << epoch_csv_header() << '\n';
    for (const EpochRecord& r : epochs) file << epoch_csv_row(r) << '\n';
    file.flush();
    if (!file) throw OutputError(file_message(path.string(), "cannot write the training log"));
  }
  out.commit();
}

fs::path optimizer_path(const fs::path& checkpoint) { return fs::path(checkpoint.string() + ".adam"); }

void save_optimizer(const torch::optim::Adam& optimizer, const fs::path& path) {
  AtomicOutput out(path, Overwrite::allow);
  try {
    torch::serialize::OutputArchive archive;
    optimizer.save(archive);
    archive.save_to(out.temp_path().string());
  } catch (const c10::Error& e) {
    throw OutputError(file_message(path.string(), std::string("cannot write the optimizer state: ") + e.what_without_backtrace()));
  }
  out.commit();
}

bool load_optimizer(torch::optim::Adam& optimizer, const fs::path& path) {
  if (!fs::exists(path)) return false;
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path.string());
    optimizer.load(archive);
  } catch (const c10::Error& e) {
    throw InputError(file_message(path.string(), std::string("cannot read the optimizer state: ") + e.what_without_backtrace()));
  }
  return true;
}

void check_training_outputs(const TrainOptions& options, const fs::path& checkpoint) {
  if (options.output.empty()) throw UsageError("no output model path given");
  std::vector<PlannedOutput> planned;
  for (const fs::path& path : {options.output, options.log_csv, checkpoint, optimizer_path(checkpoint)})
    if (!path.empty()) planned.push_back({path, false});
  // A resumed run continues the same files, so it may replace them.
  check_outputs(planned, options.overwrite || !options.resume.empty() ? Overwrite::allow : Overwrite::refuse);
}

std::vector<int> actors_of_takes(const Dataset& data, const std::vector<std::size_t>& takes) {
  std::vector<int> actors;
  for (std::size_t t : takes)
    if (data.takes[t].source.actor >= 1) actors.push_back(data.takes[t].source.actor);
  std::sort(actors.begin(), actors.end());
  actors.erase(std::unique(actors.begin(), actors.end()), actors.end());
  return actors;
}

std::string rng_state(const std::mt19937& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

void restore_rng(std::mt19937& rng, const std::string& state) {
  std::istringstream in(state);
  in >> rng;
  if (!in) throw InputError("the checkpoint's shuffling state is corrupt");
}

// torch's own generator draws the dropout masks; a resumed run needs it where the
// interrupted one left it, or its epochs drop other units. Its state is a byte tensor,
// kept as hex in the checkpoint.
std::string torch_rng_state() {
  at::Generator generator = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(generator.mutex());
  const torch::Tensor state = generator.get_state().contiguous();
  static const char* const kDigits = "0123456789abcdef";
  std::string text;
  const auto* bytes = state.data_ptr<std::uint8_t>();
  for (std::int64_t i = 0; i < state.numel(); ++i) {
    text += kDigits[bytes[i] >> 4];
    text += kDigits[bytes[i] & 15];
  }
  return text;
}

void restore_torch_rng(const std::string& text) {
  if (text.size() % 2 != 0) throw InputError("the checkpoint's dropout generator state is corrupt");
  torch::Tensor state = torch::empty({static_cast<std::int64_t>(text.size() / 2)}, torch::kUInt8);
  auto* bytes = state.data_ptr<std::uint8_t>();
  const auto digit = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    throw InputError("the checkpoint's dropout generator state is corrupt");
  };
  for (std::size_t i = 0; i < text.size() / 2; ++i)
    bytes[i] = static_cast<std::uint8_t>(digit(text[2 * i]) * 16 + digit(text[2 * i + 1]));
  at::Generator generator = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(generator.mutex());
  try {
    generator.set_state(state);
  } catch (const c10::Error&) {
    throw InputError("the checkpoint's dropout generator state is corrupt");
  }
}

}  // namespace

fs::path default_checkpoint_path(const fs::path& output) {
  fs::path path = output;
  path.replace_filename(output.stem().string() + ".last" + output.extension().string());
  return path;
}

std::string find_git_commit(const fs::path& start) {
  std::error_code ec;
  fs::path dir = fs::absolute(start, ec);
  if (ec) return {};
  for (; !dir.empty(); dir = dir.parent_path()) {
    fs::path git = dir / ".git";
    if (fs::is_regular_file(git)) {  // a worktree or submodule: "gitdir: PATH"
      const std::string line = read_first_line(git);
      if (line.rfind("gitdir: ", 0) != 0) return {};
      git = fs::path(line.substr(8));
      if (git.is_relative()) git = dir / git;
    }
    if (fs::is_directory(git)) {
      const std::string head = read_first_line(git / "HEAD");
      if (head.rfind("ref: ", 0) != 0) return head;  // detached HEAD holds the hash itself
      const std::string ref = head.substr(5);
      // A linked worktree keeps its refs in the common directory.
      fs::path common = git;
      if (fs::exists(git / "commondir")) common = git / read_first_line(git / "commondir");
      for (const fs::path& base : {git, common}) {
        if (fs::exists(base / ref)) return read_first_line(base / ref);
      }
      std::ifstream packed(common / "packed-refs");
      std::string line;
      while (std::getline(packed, line)) {
        if (line.size() > 41 && line.compare(41, std::string::npos, ref) == 0) return line.substr(0, 40);
      }
      return {};
    }
    if (dir == dir.root_path()) break;
  }
  return {};
}

std::string epoch_csv_header() {
  return "epoch,train_position,train_motion,val_position,val_motion,train_position_au,train_motion_au,"
         "val_position_au,val_motion_au,score,seconds,best";
}

std::string epoch_csv_row(const EpochRecord& r) {
  std::string row = std::to_string(r.epoch);
  for (double v : {r.train_position, r.train_motion, r.val_position, r.val_motion, r.train_position_au,
                   r.train_motion_au, r.val_position_au, r.val_motion_au, r.score})
    row += "," + format_double(v);
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%.2f", r.seconds);
  row += std::string(",") + seconds + "," + (r.best ? "1" : "0");
  return row;
}

TrainResult train_model(const TrainOptions& options, ProgressSink& progress) {
  features::FeatureConfig config;
  config.window_ms = options.window_ms;
  config.validate();
  if (options.data.empty()) throw UsageError("no training data given");
  int unpaired = 0;
  std::vector<TakeSource> sources = find_takes(options.data, &unpaired);
  // With named training actors only they and the validation actors are loaded.
  if (!options.train_actors.empty()) {
    std::vector<int> needed = options.train_actors;
    needed.insert(needed.end(), options.val_actors.begin(), options.val_actors.end());
    sources = select_actors(sources, needed, true);
    if (sources.empty()) throw UsageError("the data hold no take of the training or validation actors");
  }
  Dataset data = load_dataset(sources, options.aus, config, progress);
  data.unpaired_files = unpaired;
  return train_model(options, data, progress);
}

void keep_large_blocks_in_the_heap() {
  constexpr int kMmapThreshold = 512 << 20;
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, 2 * kMmapThreshold);
}

TrainResult train_model(const TrainOptions& options, const Dataset& data, ProgressSink& progress) {
  if (options.epochs < 1) throw UsageError("the number of epochs must be at least 1");
  if (options.batch < 1) throw UsageError("the batch size must be at least 1 pair");
  if (options.batch_takes < 1) throw UsageError("the batch size must be at least 1 take");
  if (!(options.learning_rate > 0)) throw UsageError("the learning rate must be positive");
  if (data.aus != options.aus) throw UsageError("the data were loaded for other AUs than the options name");
  for (int actor : options.train_actors)
    if (std::find(options.val_actors.begin(), options.val_actors.end(), actor) != options.val_actors.end())
      throw UsageError("actor " + std::to_string(actor) + " is both a training and a validation actor");

  const fs::path checkpoint = options.checkpoint.empty() ? default_checkpoint_path(options.output) : options.checkpoint;
  check_training_outputs(options, checkpoint);
  set_threads(options.threads);
  keep_large_blocks_in_the_heap();

  // ---- the split, by actor ----
  const std::vector<std::size_t> val_takes = take_indices(data, options.val_actors, true);
  const std::vector<std::size_t> train_takes = options.train_actors.empty()
                                                   ? take_indices(data, options.val_actors, false)
                                                   : take_indices(data, options.train_actors, true);
  if (train_takes.empty()) throw UsageError("no training takes: every take belongs to a validation actor");
  if (!options.val_actors.empty() && val_takes.empty())
    throw UsageError("no takes of the validation actors in the data");

  features::FeatureConfig config = data.features;
  config.window_ms = options.window_ms;
  config.validate();
  model::ModelSpec spec{options.arch, config, options.aus};

  // ---- the model: fresh, or resumed ----
  model::Model model;
  std::mt19937 rng(static_cast<std::mt19937::result_type>(options.seed));
  RunningTermNormalizer normalizer;
  std::vector<EpochRecord> epochs;
  int best_epoch = 0;
  double best_score = std::numeric_limits<double>::infinity();
  const AuStatistics stats = au_statistics(data, train_takes);
  if (options.resume.empty()) {
    torch::manual_seed(options.seed);
    model = model::make_model(spec);
    model.targets.mean = stats.mean;
    model.targets.stddev = stats.stddev;
  } else {
    model = model::load_model(options.resume);
    if (model.spec.arch != spec.arch || model.spec.features != spec.features || model.spec.aus != spec.aus)
      throw UsageError(file_message(options.resume.string(),
                                    "was trained as " + model::to_string(model.spec.arch) + " " +
                                        std::to_string(model.spec.features.window_ms) +
                                        " ms on other AUs or features than asked to resume with"));
    const nlohmann::json state = model.info.value("checkpoint", nlohmann::json::object());
    if (state.contains("rng")) restore_rng(rng, state.at("rng").get<std::string>());
    if (state.contains("torch_rng")) restore_torch_rng(state.at("torch_rng").get<std::string>());
    if (state.contains("normalizer")) {
      RunningTermNormalizer::State s;
      s.position_average = state["normalizer"].at("position_average").get<double>();
      s.motion_average = state["normalizer"].at("motion_average").get<double>();
      s.steps = state["normalizer"].at("steps").get<std::int64_t>();
      normalizer.restore(s);
    }
    for (const auto& j : model.info.value("training", nlohmann::json::object()).value("log", nlohmann::json::array()))
      epochs.push_back(epoch_from_json(j));
    best_epoch = state.value("best_epoch", 0);
    best_score = state.value("best_score", best_score);
  }
  model.network->train();

  torch::optim::Adam optimizer(model.network->parameters(), torch::optim::AdamOptions(options.learning_rate));
  TrainResult result;
  if (!options.resume.empty()) result.optimizer_restored = load_optimizer(optimizer, optimizer_path(options.resume));

  // ---- samples ----
  // Each epoch cuts the takes into disjoint pairs afresh (batch.h: epoch_pairs) and
  // shuffles them; both depend on the shuffling state alone, so a resumed run sees the
  // epochs the uninterrupted one saw.
  if (valid_pairs(data, train_takes).empty())
    throw UsageError("the training takes have no pair of consecutive valid frames");
  std::vector<FrameRef> pairs;
  // With augmentation each epoch has its own degraded copy of the training takes, and an
  // assembler over it; without, one assembler over the data serves every epoch.
  std::optional<Dataset> epoch_data;
  std::optional<BatchAssembler> assembler;
  if (!options.augment.any()) assembler.emplace(data, config, model.targets.mean, model.targets.stddev);
  const ValidationSet validation(data, options.val_actors.empty() ? std::vector<std::size_t>{} : val_takes,
                                 model.targets);

  nlohmann::json data_summary = {
      {"source", options.data.string()},
      {"aus", options.aus},
      {"train_actors", actors_of_takes(data, train_takes)},
      {"validation_actors", actors_of_takes(data, val_takes)},
      {"train_takes", train_takes.size()},
      {"validation_takes", options.val_actors.empty() ? 0 : val_takes.size()},
      {"train_frames", stats.frames},
      {"train_pairs_per_epoch", stats.frames / 2},
      {"validation_frames", validation.frames()},
      {"validation_pairs", validation.pairs()},
      {"unpaired_files", data.unpaired_files}};
  std::string commit = options.commit;
  if (commit.empty()) commit = find_git_commit(fs::current_path());
  if (commit.empty()) {
    // Run from elsewhere: the program itself usually sits in a build directory inside the
    // checkout it was built from.
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) commit = find_git_commit(exe.parent_path());
  }

  // Per-AU variance: squared normalized errors times it are squared errors on the 0-5 scale.
  const torch::Tensor variance = [&] {
    std::vector<float> v;
    for (float sd : model.targets.stddev) v.push_back(sd * sd);
    return torch::tensor(v);
  }();
  const auto batch_size = static_cast<std::size_t>(options.batch);
  double trained_seconds = 0;
  int trained_epochs = 0;
  const int first_epoch = static_cast<int>(epochs.size()) + 1;

  const bool sequences = model.network->reads_sequences();
  std::vector<std::size_t> epoch_takes = train_takes;
  for (int epoch = first_epoch; epoch <= options.epochs; ++epoch) {
    const Clock::time_point start = Clock::now();
    // Window networks: disjoint consecutive-frame pairs, shuffled, `batch` a minibatch.
    // Sequence networks: the takes, shuffled, `batch_takes` a minibatch, with every pair.
    std::size_t batches_all = 0;
    if (sequences) {
      // A fresh permutation of the takes' order, not of the last epoch's: the epoch's
      // order then depends on the shuffling state alone, so a resumed run sees it too.
      epoch_takes = train_takes;
      std::shuffle(epoch_takes.begin(), epoch_takes.end(), rng);
      const auto per = static_cast<std::size_t>(options.batch_takes);
      batches_all = (epoch_takes.size() + per - 1) / per;
    } else {
      pairs = epoch_pairs(data, train_takes, rng);
      std::shuffle(pairs.begin(), pairs.end(), rng);
      batches_all = (pairs.size() + batch_size - 1) / batch_size;
    }
    const std::size_t batches = options.max_batches_per_epoch > 0
                                    ? std::min(batches_all, static_cast<std::size_t>(options.max_batches_per_epoch))
                                    : batches_all;
    if (options.augment.any()) {
      assembler.reset();
      epoch_data.emplace(augmented_dataset(data, train_takes, options.augment, options.seed, epoch));
      assembler.emplace(*epoch_data, config, model.targets.mean, model.targets.stddev);
    }
    progress.begin("epoch " + std::to_string(epoch) + "/" + std::to_string(options.epochs), static_cast<long>(batches));

    double sum_position = 0, sum_motion = 0, sum_position_au = 0, sum_motion_au = 0;
    std::size_t seen = 0;
    model.network->train();
    for (std::size_t b = 0; b < batches; ++b) {
      optimizer.zero_grad();
      torch::Tensor predicted, targets;
      std::size_t count = 0;  // pairs
      if (sequences) {
        const auto per = static_cast<std::size_t>(options.batch_takes);
        const std::size_t first = b * per;
        const BatchAssembler::SequenceBatch batch =
            assembler->assemble_takes(epoch_takes.data() + first, std::min(per, epoch_takes.size() - first));
        if (batch.pairs == 0) continue;
        predicted = BatchAssembler::predict(*model.network, batch);
        targets = batch.targets;
        count = static_cast<std::size_t>(batch.pairs);
      } else {
        const std::size_t first = b * batch_size;
        count = std::min(batch_size, pairs.size() - first);
        const BatchAssembler::Batch batch = assembler->assemble_pairs(pairs.data() + first, count);
        predicted = BatchAssembler::predict(*model.network, batch);
        targets = batch.targets;
      }
      const LossTerms terms = pair_loss_terms(predicted, targets);
      const torch::Tensor loss = normalizer.combine(terms);
      loss.backward();
      if (options.clip_grad_norm > 0) torch::nn::utils::clip_grad_norm_(model.network->parameters(), options.clip_grad_norm);
      optimizer.step();

      // The AU-scale terms weigh each AU's squared error by its variance.
      {
        torch::NoGradGuard no_grad;
        const torch::Tensor error = (predicted - targets).detach();
        const auto n = static_cast<std::int64_t>(count);
        const torch::Tensor motion = error.narrow(0, n, n) - error.narrow(0, 0, n);
        sum_position_au += 0.5 * (error.pow(2) * variance).sum(1).mean().item<double>() * static_cast<double>(count);
        sum_motion_au += 0.5 * (motion.pow(2) * variance).sum(1).mean().item<double>() * static_cast<double>(count);
      }
      sum_position += terms.position.item<double>() * static_cast<double>(count);
      sum_motion += terms.motion.item<double>() * static_cast<double>(count);
      seen += count;
      progress.advance(static_cast<long>(b + 1));
    }
    progress.end();

    EpochRecord record;
    record.epoch = epoch;
    record.train_position = sum_position / static_cast<double>(seen);
    record.train_motion = sum_motion / static_cast<double>(seen);
    record.train_position_au = sum_position_au / static_cast<double>(seen);
    record.train_motion_au = sum_motion_au / static_cast<double>(seen);

    ValidationResult validated;
    if (validation.frames() > 0) {
      validated = validation.run(*model.network);
      record.val_position = validated.position;
      record.val_motion = validated.motion;
      record.val_position_au = validated.position_au;
      record.val_motion_au = validated.motion_au;
      record.score = validated.score;
    } else {
      record.val_position = record.val_motion = record.val_position_au = record.val_motion_au =
          std::numeric_limits<double>::quiet_NaN();
      record.score = record.train_position + record.train_motion;
    }
    record.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    record.best = record.score < best_score;
    if (record.best) {
      best_score = record.score;
      best_epoch = epoch;
    }
    epochs.push_back(record);
    trained_seconds += record.seconds;
    ++trained_epochs;

    // ---- files: the log, the best model, the latest state ----
    nlohmann::json log = nlohmann::json::array();
    for (const EpochRecord& r : epochs) log.push_back(to_json(r));
    model.info = nlohmann::json::object();
    model.info["architecture"] = model::to_string(spec.arch);
    model.info["window_ms"] = config.window_ms;
    model.info["features"] = model::to_json(config);
    model.info["aus"] = options.aus;
    model.info["normalization"] = {{"mean", model.targets.mean}, {"stddev", model.targets.stddev}};
    model.info["data"] = data_summary;
    model.info["augment"] = {{"families", options.augment.text()}, {"share", options.augment.share}};
    model.info["training"] = {{"command", options.command_line},
                              {"commit", commit.empty() ? "unknown" : commit},
                              {"epochs", epoch},
                              {"batch_pairs", options.batch},
                              {"batch_takes", options.batch_takes},
                              {"learning_rate", options.learning_rate},
                              {"optimizer", "Adam"},
                              {"seed", options.seed},
                              {"loss", "Karras position + motion terms, each divided by its running average"},
                              {"log", log}};
    model.info["licence"] = kRavdessLicenceNote;
    model.info["checkpoint"] = {{"epoch", epoch},
                                {"rng", rng_state(rng)},
                                {"torch_rng", torch_rng_state()},
                                {"normalizer",
                                 {{"position_average", normalizer.state().position_average},
                                  {"motion_average", normalizer.state().motion_average},
                                  {"steps", normalizer.state().steps}}},
                                {"best_epoch", best_epoch},
                                {"best_score", best_score}};
    // The validation block describes the weights of the file it is in: the best model's
    // own epoch, and the checkpoint's latest epoch.
    nlohmann::json metrics = nlohmann::json::object();
    if (validation.frames() > 0) {
      const std::vector<AuMetrics> per_au = validation.au_metrics(validated);
      for (std::size_t a = 0; a < per_au.size(); ++a) metrics[options.aus[a]] = to_json(per_au[a]);
    }
    model.info["validation"] = {{"epoch", epoch},
                                {"position", finite_or_null(record.val_position)},
                                {"motion", finite_or_null(record.val_motion)},
                                {"position_au", finite_or_null(record.val_position_au)},
                                {"motion_au", finite_or_null(record.val_motion_au)},
                                {"score", record.score},
                                {"per_au", metrics}};
    if (record.best) model::save_model(model, options.output, Overwrite::allow);
    model::save_model(model, checkpoint, Overwrite::allow);
    save_optimizer(optimizer, optimizer_path(checkpoint));
    if (!options.log_csv.empty()) write_log(options.log_csv, epochs);
    if (options.on_epoch) options.on_epoch(record);
  }

  result.epochs = epochs;
  result.best_epoch = best_epoch;
  result.best_score = best_score;
  result.model_path = options.output;
  result.checkpoint_path = checkpoint;
  result.data_summary = data_summary;
  result.seconds_per_epoch = trained_epochs > 0 ? trained_seconds / trained_epochs : 0;
  return result;
}

}  // namespace voiceface::train
