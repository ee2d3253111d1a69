#pragma once
// Training augmentation: every epoch, each training take is heard through a randomly
// drawn chain of degradations (degrade/degrade.h) instead of as recorded, so the model
// learns the face from speech as users record it, not only as a studio does.
//
// The chain for one take in one epoch, each step drawn independently, in the order sound
// meets them (the talker's speed, the room, the room's noise, the recorder's level, the
// channel):
//   speed      p 0.3   factor uniform 0.9-1.1 (the labels are retimed with it)
//   reverb     p 0.3   RT60 uniform 0.2-1.0 s, direct-to-reverberant ratio -3 to +6 dB
//   noise      p 0.6   white, pink, brown or babble of other training actors, SNR 0-30 dB
//   level      p 0.3   -20 to +6 dB, clipped at full scale
//   telephone  p 0.1   8 kHz, 300-3400 Hz, mu-law
//   codec      p 0.15  MP3 64 kbit/s or Opus 16 kbit/s
// and a take gets a chain at all with probability `share` (default 0.8), so a fifth of
// every epoch stays clean. A family left out of the recipe is never drawn.
//
// Reproducible: the chain and its random samples come from a generator seeded with (the
// run's seed, the epoch, the take's index), nothing else, so a resumed run, or a run with
// other threads, hears exactly the same epochs. Validation stays clean, so the best epoch
// is chosen as before and scores compare with unaugmented runs.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "degrade/degrade.h"
#include "train/dataset.h"

namespace voiceface::train {

struct AugmentRecipe {
  bool speed = false, reverb = false, noise = false, babble = false, level = false, telephone = false, codec = false;
  double share = 0.8;  // of the takes, each epoch

  bool any() const { return speed || reverb || noise || babble || level || telephone || codec; }
  // "none", "all", or the families: "speed,reverb,noise,babble,level,telephone,codec".
  std::string text() const;
};

// "none", "all", or a comma-separated list of the families above. UsageError otherwise.
AugmentRecipe parse_augment_recipe(const std::string& text);
inline const char* const kAugmentFamilies = "speed, reverb, noise, babble, level, telephone, codec";

// One drawn step. Reverb carries its direct-to-reverberant ratio, which degrade's
// conditions do not name.
struct AugmentStep {
  degrade::Condition condition;
  double direct_to_reverberant_db = 0;
};

// The chain for one take (possibly empty: the take stays clean).
std::vector<AugmentStep> draw_chain(const AugmentRecipe& recipe, std::mt19937_64& rng);
// The generator for (seed, epoch, take).
std::mt19937_64 augment_generator(std::uint64_t seed, int epoch, std::size_t take);

// `take` heard through `chain`: the signal degraded, its features recomputed with
// `config`, its labels retimed when the speed changed (same values, times scaled).
Take degraded_take(const Take& take, const std::vector<AugmentStep>& chain, std::mt19937_64& rng,
                   const degrade::Voices& babble_voices, const features::FeatureConfig& config);

// The data one epoch trains on: the takes `train_takes` each degraded by its own drawn
// chain (babble from the other training actors' takes), every other take as it was.
Dataset augmented_dataset(const Dataset& data, const std::vector<std::size_t>& train_takes,
                          const AugmentRecipe& recipe, std::uint64_t seed, int epoch);

}  // namespace voiceface::train
