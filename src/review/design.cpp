#include "review/design.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <limits>
#include <tuple>

#include "common/csv.h"
#include "common/error.h"

namespace voiceface::review {
namespace fs = std::filesystem;

Design parse_design(const std::string& text) {
  if (text == "acr") return Design::acr;
  if (text == "dcr") return Design::dcr;
  if (text == "ab") return Design::ab;
  throw UsageError("--design " + text + ": want acr, dcr or ab");
}

const char* to_string(Design design) {
  switch (design) {
    case Design::acr: return "acr";
    case Design::dcr: return "dcr";
    case Design::ab: return "ab";
  }
  return "?";
}

std::string SourceSpec::key() const {
  std::string k;
  switch (kind) {
    case Kind::truth: k = "truth"; break;
    case Kind::model: k = "model:" + path.string(); break;
    case Kind::tracks: k = "tracks:" + path.string(); break;
    case Kind::loudness: k = "loudness"; break;
    case Kind::still: k = "still"; break;
  }
  return offset_ms == 0 ? k : k + "@" + std::to_string(offset_ms);
}

SourceSpec parse_source(const std::string& spec, const std::string& option, bool allow_offset) {
  const auto bad = [&](const std::string& why) {
    return UsageError(option + ": " + why +
                      " (want truth, model:FILE, model:, tracks:DIR, loudness or still" +
                      (allow_offset ? ", or offset:MS[:SPEC]" : "") + ")");
  };
  SourceSpec source;
  source.text = spec;
  if (spec.rfind("offset:", 0) == 0) {
    if (!allow_offset) throw bad("an offset is a trap (--trap NAME=offset:+300)");
    const std::string rest = spec.substr(7);
    const auto colon = rest.find(':');
    const std::string number = rest.substr(0, colon);
    int ms = 0;
    char extra = 0;
    if (number.empty() || std::sscanf(number.c_str(), "%d%c", &ms, &extra) != 1 || ms == 0 || ms < -5000 || ms > 5000)
      throw bad("the offset is a whole number of milliseconds, not 0, within +-5000 (e.g. offset:+300)");
    SourceSpec base = colon == std::string::npos ? parse_source("model:", option, false)
                                                 : parse_source(rest.substr(colon + 1), option, false);
    base.offset_ms = ms;
    base.text = spec;
    return base;
  }
  if (spec == "truth") {
    source.kind = SourceSpec::Kind::truth;
  } else if (spec == "loudness") {
    source.kind = SourceSpec::Kind::loudness;
  } else if (spec == "still") {
    source.kind = SourceSpec::Kind::still;
  } else if (spec.rfind("model:", 0) == 0) {
    source.kind = SourceSpec::Kind::model;
    source.path = spec.substr(6);
  } else if (spec.rfind("tracks:", 0) == 0) {
    source.kind = SourceSpec::Kind::tracks;
    source.path = spec.substr(7);
    if (source.path.empty()) throw bad("tracks: needs the directory of the CSVs");
  } else {
    throw bad("unknown source");
  }
  return source;
}

namespace {

bool is_name(const std::string& name, const std::string& allowed_punctuation) {
  if (name.empty() || name.size() > 40) return false;
  return std::all_of(name.begin(), name.end(), [&](unsigned char c) {
    return std::isalnum(c) || allowed_punctuation.find(static_cast<char>(c)) != std::string::npos;
  });
}

}  // namespace

Condition parse_condition(const std::string& text, const std::string& option, bool allow_offset) {
  const auto eq = text.find('=');
  if (eq == std::string::npos)
    throw UsageError(option + " " + text + ": want NAME=SPEC, e.g. " + option + " ours=model:");
  Condition condition;
  condition.name = text.substr(0, eq);
  if (!is_name(condition.name, "-_+."))
    throw UsageError(option + " " + text + ": the name '" + condition.name +
                     "' must be 1-40 letters, digits, '-', '_', '+' or '.'");
  condition.source = parse_source(text.substr(eq + 1), option + " " + text, allow_offset);
  return condition;
}

std::vector<Clip> read_clip_list(const fs::path& list) {
  std::ifstream in(list, std::ios::binary);
  if (!in) throw InputError(file_message(list.string(), "cannot read the clip list"));
  CsvReader csv(in);
  if (!csv.has_header()) throw InputError(file_message(list.string(), "empty clip list (want a header row with an 'audio' column)"));
  if (!csv.has_column("audio"))
    throw InputError(file_message(list.string(), "line 1: no 'audio' column (columns: audio, track)"));
  const fs::path base = list.parent_path();
  std::vector<Clip> clips;
  std::set<std::string> seen;
  while (csv.next()) {
    const auto field = [&](const char* name) { return csv.field(name); };
    const std::string where = "line " + std::to_string(csv.line()) + ": ";
    Clip clip;
    clip.name = field("audio");
    if (clip.name.empty()) throw InputError(file_message(list.string(), where + "no audio file named"));
    if (!seen.insert(clip.name).second)
      throw InputError(file_message(list.string(), where + clip.name + " is listed twice"));
    clip.audio = (base / clip.name).lexically_normal();
    if (const std::string track = field("track"); !track.empty()) clip.track = (base / track).lexically_normal();
    clips.push_back(std::move(clip));
  }
  if (clips.empty()) throw InputError(file_message(list.string(), "lists no clip"));
  return clips;
}

Question overall_question(Design design) {
  switch (design) {
    case Design::acr:
      return {"overall", "Overall, how natural does this talking face look, and how well does it go with the voice?"};
    case Design::dcr:
      return {"overall", "Compared with the reference on the left, how does the face on the right look and move with the voice?"};
    case Design::ab:
      return {"overall", "Which face looks more natural and goes better with the voice?"};
  }
  return {"overall", ""};
}

Question parse_question(const std::string& text) {
  const auto eq = text.find('=');
  Question q;
  if (eq != std::string::npos) {
    q.id = text.substr(0, eq);
    q.text = text.substr(eq + 1);
  }
  if (!is_name(q.id, "-_") || q.text.find_first_not_of(" \t") == std::string::npos)
    throw UsageError("--question " + text + ": want ID=TEXT, e.g. --question \"fit=How well does the mouth fit the voice?\"" +
                     " (the id: letters, digits, '-' and '_')");
  return q;
}

const std::vector<ScalePoint>& answer_scale(Design design) {
  // ITU-T P.910's ACR and DCR scales; the pair comparison with "no preference".
  static const std::vector<ScalePoint> acr = {{"5", "Excellent"}, {"4", "Good"}, {"3", "Fair"}, {"2", "Poor"}, {"1", "Bad"}};
  static const std::vector<ScalePoint> dcr = {{"5", "Imperceptible"},
                                              {"4", "Perceptible but not annoying"},
                                              {"3", "Slightly annoying"},
                                              {"2", "Annoying"},
                                              {"1", "Very annoying"}};
  static const std::vector<ScalePoint> ab = {{"left", "Left"}, {"none", "No preference"}, {"right", "Right"}};
  return design == Design::acr ? acr : design == Design::dcr ? dcr : ab;
}

std::string expected_answer(Design design, const std::string& trap_side) {
  if (design == Design::ab) return trap_side == "left" ? "right" : "left";
  return "1-2";
}

const Stimulus& Plan::stimulus(const std::string& id) const {
  for (const Stimulus& s : stimuli)
    if (s.id == id) return s;
  throw std::out_of_range("no stimulus " + id);
}

std::vector<std::size_t> williams_row(std::size_t k) {
  std::vector<std::size_t> row;
  std::size_t low = 1, high = k - 1;
  if (k > 0) row.push_back(0);
  for (std::size_t i = 1; i < k; ++i) row.push_back(i % 2 == 1 ? low++ : high--);
  return row;
}

// ---------------------------------------------------------------- planning

namespace {

// Platform-independent randomness: mt19937_64 is specified bit for bit; the
// distributions and std::shuffle are not, so these are ours.
class Random {
public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, n), n > 0, without modulo bias.
  std::size_t below(std::size_t n) {
    const std::uint64_t limit = std::numeric_limits<std::uint64_t>::max() - std::numeric_limits<std::uint64_t>::max() % n;
    std::uint64_t x = 0;
    do x = engine_(); while (x >= limit);
    return static_cast<std::size_t>(x % n);
  }
  template <typename T>
  void shuffle(std::vector<T>& items) {
    for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[below(i)]);
  }

private:
  std::mt19937_64 engine_;
};

// One slot of a rater's sequence before the clips are final.
struct Slot {
  std::size_t cell = 0;            // balanced unit; for a trap slot, the trap's index
  bool trap = false;
  std::size_t clip = 0;
};

std::size_t conflicts_at(const std::vector<Slot>& seq, std::size_t p) {
  std::size_t n = 0;
  if (p > 0 && seq[p - 1].clip == seq[p].clip) ++n;
  if (p + 1 < seq.size() && seq[p + 1].clip == seq[p].clip) ++n;
  return n;
}

// Swaps clips between regular slots of the same cell until no clip is twice in a row.
bool separate_clips(std::vector<Slot>& seq, Random& random) {
  std::map<std::size_t, std::vector<std::size_t>> by_cell;
  for (std::size_t p = 0; p < seq.size(); ++p)
    if (!seq[p].trap) by_cell[seq[p].cell].push_back(p);
  for (int round = 0; round < 2000; ++round) {
    std::vector<std::size_t> bad;
    for (std::size_t p = 0; p + 1 < seq.size(); ++p)
      if (seq[p].clip == seq[p + 1].clip) {
        if (!seq[p].trap) bad.push_back(p);
        if (!seq[p + 1].trap) bad.push_back(p + 1);
      }
    if (bad.empty()) return true;
    const std::size_t p = bad[random.below(bad.size())];
    const std::vector<std::size_t>& mates = by_cell[seq[p].cell];
    const std::size_t q = mates[random.below(mates.size())];
    if (q == p) continue;
    const std::size_t before = conflicts_at(seq, p) + conflicts_at(seq, q);
    std::swap(seq[p].clip, seq[q].clip);
    const std::size_t after = conflicts_at(seq, p) + conflicts_at(seq, q);
    // Keep swaps that do not make things worse, and now and then one that does, so the
    // search does not stall.
    if (after > before && random.below(8) != 0) std::swap(seq[p].clip, seq[q].clip);
  }
  return false;
}

std::string padded(char prefix, std::size_t number, std::size_t count, int min_width) {
  int width = min_width;
  for (std::size_t c = count; c >= 1000 && width < 9; c /= 10) ++width;
  char text[32];
  std::snprintf(text, sizeof text, "%c%0*zu", prefix, width, number);
  return text;
}

}  // namespace

Plan plan_kit(const PlanOptions& options) {
  const Design design = options.design;
  const std::size_t n_clips = options.clips.size();
  if (n_clips < 2) throw UsageError("--clips: an impression test needs at least 2 clips (no clip may come twice in a row)");
  if (options.conditions.empty()) throw UsageError("give at least one --condition NAME=SPEC");
  if (design == Design::ab && options.conditions.size() < 2)
    throw UsageError("--design ab compares conditions in pairs: give at least two --condition");
  if (options.raters < 1 || options.raters > 999) throw UsageError("--raters must be 1-999");
  std::set<std::string> names;
  for (const auto& list : {&options.conditions, &options.traps})
    for (const Condition& c : *list)
      if (!names.insert(c.name).second) throw UsageError("the name '" + c.name + "' is given twice (conditions and traps need distinct names)");
  if (design == Design::dcr && names.count("reference"))
    throw UsageError("'reference' is the dcr reference's name in the key: name the condition otherwise");

  Plan plan;
  plan.options = options;
  Random random(options.seed);

  // The balanced units.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // ab: condition indices
  if (design == Design::ab) {
    for (std::size_t a = 0; a < options.conditions.size(); ++a)
      for (std::size_t b = a + 1; b < options.conditions.size(); ++b) {
        pairs.emplace_back(a, b);
        plan.cells.push_back(options.conditions[a].name + "|" + options.conditions[b].name);
      }
  } else {
    for (const Condition& c : options.conditions) plan.cells.push_back(c.name);
  }
  const std::size_t k = plan.cells.size();

  // Every stimulus, unnamed yet. Index by (clip, cell, side) for regular ones.
  std::vector<Stimulus> stimuli;
  std::map<std::tuple<std::size_t, std::size_t, int>, std::size_t> regular;
  for (std::size_t c = 0; c < n_clips; ++c)
    for (std::size_t cell = 0; cell < k; ++cell)
      for (int side = 0; side < (design == Design::ab ? 2 : 1); ++side) {
        Stimulus s;
        s.clip = c;
        s.cell = cell;
        if (design == Design::ab) {
          const auto [a, b] = pairs[cell];
          s.left = options.conditions[side == 0 ? a : b].name;
          s.right = options.conditions[side == 0 ? b : a].name;
          s.condition = s.left + "|" + s.right;
        } else {
          s.condition = options.conditions[cell].name;
          if (design == Design::dcr) {
            s.left = "reference";
            s.right = s.condition;
          }
        }
        regular[{c, cell, side}] = stimuli.size();
        stimuli.push_back(std::move(s));
      }
  // Traps: each on one clip (distinct clips where there are enough), ab in both orders
  // against the first condition.
  std::vector<std::size_t> clip_pool(n_clips);
  std::iota(clip_pool.begin(), clip_pool.end(), 0);
  random.shuffle(clip_pool);
  std::map<std::pair<std::size_t, int>, std::size_t> trap_stimulus;
  for (std::size_t t = 0; t < options.traps.size(); ++t) {
    const std::size_t clip = clip_pool[t % n_clips];
    for (int side = 0; side < (design == Design::ab ? 2 : 1); ++side) {
      Stimulus s;
      s.clip = clip;
      s.trap = t;
      s.condition = options.traps[t].name;
      if (design == Design::ab) {
        s.trap_side = side == 0 ? "left" : "right";
        s.left = side == 0 ? s.condition : options.conditions.front().name;
        s.right = side == 0 ? options.conditions.front().name : s.condition;
      } else if (design == Design::dcr) {
        s.left = "reference";
        s.right = s.condition;
      }
      s.expected = expected_answer(design, s.trap_side);
      trap_stimulus[{t, side}] = stimuli.size();
      stimuli.push_back(std::move(s));
    }
  }

  // Names in a random order.
  std::vector<std::size_t> naming(stimuli.size());
  std::iota(naming.begin(), naming.end(), 0);
  random.shuffle(naming);
  std::vector<std::size_t> id_of(stimuli.size());
  for (std::size_t i = 0; i < naming.size(); ++i) {
    id_of[naming[i]] = i;
    stimuli[naming[i]].id = padded('s', i + 1, stimuli.size(), 3);
  }

  // Positions: the Latin-square pattern of cells, and the trap slots.
  std::vector<std::size_t> perm(k);
  std::iota(perm.begin(), perm.end(), 0);
  random.shuffle(perm);
  const std::vector<std::size_t> williams = williams_row(k);
  const std::size_t n_regular = k * n_clips, n_traps = options.traps.size(), length = n_regular + n_traps;
  std::vector<bool> is_trap_slot(length, false);
  for (std::size_t t = 0; t < n_traps; ++t) {
    // One trap in each of n_traps equal stretches, never at the very start.
    const std::size_t from = std::max<std::size_t>(1, t * length / n_traps), to = (t + 1) * length / n_traps;
    std::size_t p = to > from ? from + random.below(to - from) : from;
    while (p < length && is_trap_slot[p]) ++p;
    if (p >= length) p = from;
    is_trap_slot[p] = true;
    plan.trap_positions.push_back(p);
  }
  std::sort(plan.trap_positions.begin(), plan.trap_positions.end());

  for (int r = 0; r < options.raters; ++r) {
    plan.rater_ids.push_back(padded('r', static_cast<std::size_t>(r + 1), static_cast<std::size_t>(options.raters), 2));
    Random rater_random(options.seed * 1000003u + static_cast<std::uint64_t>(r) + 1);
    std::vector<Slot> seq;
    std::size_t regular_index = 0;
    std::vector<std::size_t> trap_order(n_traps);
    std::iota(trap_order.begin(), trap_order.end(), 0);
    rater_random.shuffle(trap_order);
    std::size_t next_trap = 0;
    for (std::size_t p = 0; p < length; ++p) {
      Slot slot;
      if (is_trap_slot[p]) {
        slot.trap = true;
        slot.cell = trap_order[next_trap++];
        slot.clip = stimuli[trap_stimulus.at({slot.cell, 0})].clip;
      } else {
        const std::size_t b = regular_index / k, i = regular_index % k;
        slot.cell = perm[(williams[i] + static_cast<std::size_t>(r) + b) % k];
        ++regular_index;
      }
      seq.push_back(slot);
    }
    // Clips: every cell sees every clip once, at random, then no clip twice in a row.
    bool separated = false;
    for (int attempt = 0; attempt < 50 && !separated; ++attempt) {
      std::map<std::size_t, std::vector<std::size_t>> clips_of_cell;
      for (std::size_t cell = 0; cell < k; ++cell) {
        std::vector<std::size_t>& clips = clips_of_cell[cell];
        clips.resize(n_clips);
        std::iota(clips.begin(), clips.end(), 0);
        rater_random.shuffle(clips);
      }
      for (Slot& slot : seq)
        if (!slot.trap) {
          slot.clip = clips_of_cell[slot.cell].back();
          clips_of_cell[slot.cell].pop_back();
        }
      separated = separate_clips(seq, rater_random);
    }
    if (!separated)
      throw UsageError("cannot order " + std::to_string(length) + " stimuli of " + std::to_string(n_clips) +
                       " clips so that no clip comes twice in a row: give more clips");
    std::vector<std::size_t> order;
    for (const Slot& slot : seq) {
      if (slot.trap) {
        const int side = design == Design::ab ? static_cast<int>((static_cast<std::size_t>(r) + slot.cell) % 2) : 0;
        order.push_back(id_of[trap_stimulus.at({slot.cell, side})]);
      } else {
        const int side = design == Design::ab ? static_cast<int>((static_cast<std::size_t>(r) + slot.clip + slot.cell) % 2) : 0;
        order.push_back(id_of[regular.at({slot.clip, slot.cell, side})]);
      }
    }
    plan.orders.push_back(std::move(order));
  }

  plan.stimuli.resize(stimuli.size());
  for (std::size_t i = 0; i < stimuli.size(); ++i) plan.stimuli[id_of[i]] = std::move(stimuli[i]);
  return plan;
}

}  // namespace voiceface::review
