#pragma once
// review score: the ratings of an impression test, screened and analysed.
//
//  - Raters who fail a trap are excluded and listed, as P.910's crowd practice does:
//    acr/dcr, an `overall` answer more than 1 away from the known 1-2 (4 or 5); ab,
//    preferring the side that shows the trap. A rater with no trap answered is excluded
//    too (not screened).
//  - Per condition and question (acr/dcr): MOS over the kept raters' ratings, with its
//    95% confidence interval (Student t over the n ratings), n and the standard deviation.
//    ab: each condition's preference share, (wins + ties / 2) / comparisons, with
//    Wilson's 95% interval.
//  - Pairs of conditions: a Wilcoxon signed-rank test over raters of the per-rater means
//    (ab: of each rater's preferences for one side minus the other), and for ab a binomial
//    test of the pooled preferences (ties left out); Holm-corrected within each question.
//  - Each rater's agreement with the panel: Pearson's r between their answers and the
//    mean of the other kept raters on the same items (ab: +1 / 0 / -1 for the pair's
//    first / none / second condition).
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "common/progress.h"
#include "review/design.h"

namespace voiceface::review {

// What `score` needs of a kit (KIT/experimenter/kit.json and key.csv).
struct KitKey {
  Design design = Design::acr;
  std::vector<Question> questions;
  std::vector<std::string> conditions;
  std::vector<std::string> raters;
  std::map<std::string, Stimulus> stimuli;  // by id; `clip` indexes `clips`
  std::vector<std::string> clips;
};
// InputError naming the file when the kit is missing or malformed.
KitKey read_kit(const std::filesystem::path& kit);

struct Rating {
  std::string rater, stimulus, question, answer;
  double response_ms = 0;
};
// Every row of the ratings files, checked against the kit: InputError naming the file and
// line for an unknown rater, stimulus, question or answer, or two different answers to
// the same question (the same answer twice, e.g. one file given twice, counts once).
std::vector<Rating> read_ratings(const KitKey& kit, const std::vector<std::filesystem::path>& files);

struct ConditionScore {
  std::string name;
  std::size_t n = 0;       // ratings (ab: comparisons)
  std::size_t raters = 0;  // raters contributing
  double mos = 0, sd = 0, ci_low = 0, ci_high = 0;  // ab: mos is the preference share, sd NaN
  std::size_t wins = 0, losses = 0, ties = 0;       // ab
};

struct PairScore {
  std::string a, b;
  std::size_t raters = 0;        // raters with both (the signed-rank test's sample before zeros)
  double mean_difference = 0;    // mean over raters of a - b (ab: preferences for a minus for b)
  double v = 0, p = 1, p_holm = 1;  // Wilcoxon signed-rank
  bool exact = false;
  std::size_t prefer_a = 0, prefer_b = 0, no_preference = 0;  // ab
  double binomial_p = 1, binomial_p_holm = 1;                 // ab
};

struct QuestionScore {
  Question question;
  std::vector<ConditionScore> conditions;
  std::vector<PairScore> pairs;
};

struct RaterScore {
  std::string id;
  std::size_t answers = 0;   // regular stimuli answered on `overall`
  std::size_t traps = 0, traps_failed = 0;
  bool excluded = false;
  std::string reason;        // why excluded
  double agreement = 0;      // NaN when undefined
  double mean_response_ms = 0;
};

struct ScoreReport {
  Design design = Design::acr;
  std::vector<QuestionScore> questions;
  std::vector<RaterScore> raters;  // every rater with ratings
  std::size_t kept() const;
};

ScoreReport score(const KitKey& kit, const std::vector<Rating>& ratings);

struct ScoreOptions {
  std::filesystem::path kit;
  std::vector<std::filesystem::path> ratings;
  std::filesystem::path out_dir;  // report.md, chart PNGs, scores.csv
  std::filesystem::path json;     // optional
  bool overwrite = false;
};
// Reads, scores and writes REPORT_DIR (as a whole, atomically) and the JSON. Returns the
// report's path.
std::string run_review_score(const ScoreOptions& options, ProgressSink& progress);

// The JSON document --json writes.
std::string report_json(const ScoreReport& report);
std::string report_markdown(const ScoreReport& report, const KitKey& kit, const std::vector<std::filesystem::path>& files);

}  // namespace voiceface::review
