#include "train/augment.h"

#include <numeric>
#include <sstream>

#include "common/error.h"

namespace voiceface::train {
namespace {

struct FamilyFlag {
  const char* name;
  bool AugmentRecipe::*flag;
};
constexpr FamilyFlag kFlags[] = {{"speed", &AugmentRecipe::speed},         {"reverb", &AugmentRecipe::reverb},
                                 {"noise", &AugmentRecipe::noise},         {"babble", &AugmentRecipe::babble},
                                 {"level", &AugmentRecipe::level},         {"telephone", &AugmentRecipe::telephone},
                                 {"codec", &AugmentRecipe::codec}};

bool chance(std::mt19937_64& rng, double p) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng) < p; }
double uniform(std::mt19937_64& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

// rate x numerator / denominator, exactly, reduced.
FrameRate scaled_rate(FrameRate rate, std::int64_t numerator, std::int64_t denominator) {
  std::int64_t num = static_cast<std::int64_t>(rate.num) * numerator, den = static_cast<std::int64_t>(rate.den) * denominator;
  const std::int64_t g = std::gcd(num, den);
  num /= g;
  den /= g;
  if (num > 2147483647 || den > 2147483647) throw std::overflow_error("a retimed frame rate does not fit");
  return FrameRate{static_cast<int>(num), static_cast<int>(den)};
}

}  // namespace

std::string AugmentRecipe::text() const {
  std::string families;
  bool all = true;
  for (const FamilyFlag& f : kFlags) {
    if (!(this->*f.flag)) {
      all = false;
      continue;
    }
    if (!families.empty()) families += ",";
    families += f.name;
  }
  return families.empty() ? "none" : all ? "all" : families;
}

AugmentRecipe parse_augment_recipe(const std::string& text) {
  AugmentRecipe recipe;
  if (text == "none") return recipe;
  if (text == "all") {
    for (const FamilyFlag& f : kFlags) recipe.*f.flag = true;
    return recipe;
  }
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    bool known = false;
    for (const FamilyFlag& f : kFlags)
      if (item == f.name) known = recipe.*f.flag = true;
    if (!known)
      throw UsageError("--augment '" + text + "': unknown family '" + item + "' (none, all, or a list of " +
                       kAugmentFamilies + ")");
  }
  if (!recipe.any()) throw UsageError("--augment '" + text + "': name none, all, or some of " + kAugmentFamilies);
  return recipe;
}

std::mt19937_64 augment_generator(std::uint64_t seed, int epoch, std::size_t take) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(epoch), static_cast<std::uint32_t>(take), 0x61756721u};
  return std::mt19937_64(sequence);
}

std::vector<AugmentStep> draw_chain(const AugmentRecipe& recipe, std::mt19937_64& rng) {
  using degrade::Condition;
  using degrade::Kind;
  std::vector<AugmentStep> chain;
  if (!recipe.any() || !chance(rng, recipe.share)) return chain;
  // Every draw happens whether or not its family is on, so turning one family off does
  // not change what the others draw.
  const bool speed = chance(rng, 0.3), reverb = chance(rng, 0.3), noise = chance(rng, 0.6),
             level = chance(rng, 0.3), telephone = chance(rng, 0.1), codec = chance(rng, 0.15);
  const double factor = uniform(rng, 0.9, 1.1), rt60 = uniform(rng, 0.2, 1.0), drr = uniform(rng, -3.0, 6.0),
               snr = uniform(rng, 0.0, 30.0), gain = uniform(rng, -20.0, 6.0);
  const int colour = std::uniform_int_distribution<int>(0, 3)(rng);
  const bool mp3 = chance(rng, 0.5);

  if (speed && recipe.speed) chain.push_back({Condition{Kind::speed, factor}, 0});
  if (reverb && recipe.reverb) chain.push_back({Condition{Kind::reverb, rt60}, drr});
  if (noise) {
    // Babble is one of the four colours; with one of noise/babble off, the other takes all.
    const bool babble = recipe.babble && (colour == 3 || !recipe.noise);
    const Kind kinds[] = {Kind::white_noise, Kind::pink_noise, Kind::brown_noise};
    if (babble) chain.push_back({Condition{Kind::babble, snr}, 0});
    else if (recipe.noise) chain.push_back({Condition{kinds[colour % 3], snr}, 0});
  }
  if (level && recipe.level) chain.push_back({Condition{Kind::gain, gain}, 0});
  if (telephone && recipe.telephone) chain.push_back({Condition{Kind::telephone, 0}, 0});
  if (codec && recipe.codec) chain.push_back({mp3 ? Condition{Kind::mp3, 64} : Condition{Kind::opus, 16}, 0});
  return chain;
}

Take degraded_take(const Take& take, const std::vector<AugmentStep>& chain, std::mt19937_64& rng,
                   const degrade::Voices& babble_voices, const features::FeatureConfig& config) {
  if (chain.empty()) return take;
  Take degraded;
  degraded.source = take.source;
  degraded.labels = take.labels;
  std::vector<float> signal = take.signal.samples;
  for (const AugmentStep& step : chain) {
    if (step.condition.kind == degrade::Kind::speed) {
      degrade::SpeedChange change = degrade::change_speed(signal, step.condition.value);
      signal = std::move(change.signal);
      // Played at source_rate / 16000 times the speed: a label at t is now at
      // t x 16000 / source_rate, i.e. the label rate grows by the same factor.
      degraded.labels = degraded.labels.with_rate(
          scaled_rate(degraded.labels.rate(), change.source_rate, AnalysisSignal::kSampleRate));
    } else if (step.condition.kind == degrade::Kind::reverb) {
      signal = degrade::reverberate(signal, step.condition.value, rng, step.direct_to_reverberant_db);
    } else {
      signal = degrade::apply(step.condition, signal, rng, babble_voices);
    }
  }
  degraded.signal.samples = std::move(signal);
  degraded.features = features::autocorrelation_frames(degraded.signal, config);
  return degraded;
}

Dataset augmented_dataset(const Dataset& data, const std::vector<std::size_t>& train_takes,
                          const AugmentRecipe& recipe, std::uint64_t seed, int epoch) {
  Dataset epoch_data = data;
  if (!recipe.any()) return epoch_data;
  for (const std::size_t index : train_takes) {
    const Take& take = data.takes[index];
    std::mt19937_64 rng = augment_generator(seed, epoch, index);
    const std::vector<AugmentStep> chain = draw_chain(recipe, rng);
    if (chain.empty()) continue;
    // Babble: other speakers only, so the crowd never talks with the take's own voice.
    degrade::Voices voices;
    for (const std::size_t other : train_takes)
      if (other != index && (take.source.actor < 0 || data.takes[other].source.actor != take.source.actor))
        voices.push_back(&data.takes[other].signal.samples);
    epoch_data.takes[index] = degraded_take(take, chain, rng, voices, data.features);
  }
  return epoch_data;
}

}  // namespace voiceface::train
