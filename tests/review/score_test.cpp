// Scoring on synthetic ratings with known answers: MOS, its interval and SD as computed
// by hand, the exclusion of a rater who fails a trap (and of one who answers none), the
// pairwise tests, and the ab preferences.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "review/score.h"

namespace voiceface::review {
namespace {

// acr: conditions A, B, C on clips c0..c2, one trap on c0; raters r01..r05.
KitKey acr_kit() {
  KitKey kit;
  kit.design = Design::acr;
  kit.questions = {{"overall", "?"}, {"fit", "?"}};
  kit.conditions = {"A", "B", "C"};
  kit.raters = {"r01", "r02", "r03", "r04", "r05"};
  kit.clips = {"c0.wav", "c1.wav", "c2.wav"};
  for (std::size_t c = 0; c < 3; ++c)
    for (const std::string& condition : kit.conditions) {
      Stimulus s;
      s.id = condition + std::to_string(c);
      s.clip = c;
      s.condition = condition;
      kit.stimuli[s.id] = s;
    }
  Stimulus trap;
  trap.id = "T";
  trap.condition = "frozen";
  trap.trap = 0;
  trap.expected = "1-2";
  kit.stimuli["T"] = trap;
  return kit;
}

std::vector<Rating> acr_ratings() {
  // overall, per rater, clips 0..2 of A, B, C.
  const std::map<std::string, std::map<std::string, std::vector<int>>> overall = {
      {"r01", {{"A", {5, 5, 4}}, {"B", {3, 3, 2}}, {"C", {1, 2, 1}}}},
      {"r02", {{"A", {4, 4, 5}}, {"B", {3, 2, 3}}, {"C", {2, 1, 1}}}},
      {"r03", {{"A", {5, 4, 4}}, {"B", {2, 3, 3}}, {"C", {1, 1, 2}}}},
      {"r04", {{"A", {1, 1, 1}}, {"B", {5, 5, 5}}, {"C", {5, 5, 5}}}},  // fails the trap
      {"r05", {{"A", {1, 1, 1}}, {"B", {1, 1, 1}}, {"C", {1, 1, 1}}}},  // answers no trap
  };
  const std::map<std::string, std::string> trap = {{"r01", "1"}, {"r02", "2"}, {"r03", "3"}, {"r04", "5"}};
  std::vector<Rating> ratings;
  for (const auto& [rater, by_condition] : overall) {
    for (const auto& [condition, values] : by_condition)
      for (std::size_t c = 0; c < values.size(); ++c) {
        ratings.push_back({rater, condition + std::to_string(c), "overall", std::to_string(values[c]), 1000});
        ratings.push_back({rater, condition + std::to_string(c), "fit", "3", 500});
      }
    if (trap.count(rater)) ratings.push_back({rater, "T", "overall", trap.at(rater), 800});
  }
  return ratings;
}

TEST(ReviewScore, MosAndIntervalAreTheHandComputation) {
  const KitKey kit = acr_kit();
  const ScoreReport report = score(kit, acr_ratings());
  ASSERT_EQ(report.questions.size(), 2u);
  const QuestionScore& overall = report.questions[0];
  ASSERT_EQ(overall.conditions.size(), 3u);
  // A over the kept raters r01-r03: 5 5 4 4 4 5 5 4 4 -> mean 40/9; SS = 4 (5/9)^2 + 5 (4/9)^2
  // = 20/9; SD = sqrt(20/9 / 8); the interval +- t(0.975, 8) SD / 3 with t = 2.3060041.
  const double mean_a = 40.0 / 9, sd_a = std::sqrt(20.0 / 9 / 8), half_a = 2.3060041 * sd_a / 3;
  const ConditionScore& a = overall.conditions[0];
  EXPECT_EQ(a.name, "A");
  EXPECT_EQ(a.n, 9u);
  EXPECT_EQ(a.raters, 3u);
  EXPECT_NEAR(a.mos, mean_a, 1e-12);
  EXPECT_NEAR(a.sd, sd_a, 1e-12);
  EXPECT_NEAR(a.ci_low, mean_a - half_a, 1e-6);
  EXPECT_NEAR(a.ci_high, mean_a + half_a, 1e-6);
  // B: 3 3 2 3 2 3 2 3 3 -> 24/9; C: 1 2 1 2 1 1 1 1 2 -> 12/9.
  EXPECT_NEAR(overall.conditions[1].mos, 24.0 / 9, 1e-12);
  EXPECT_NEAR(overall.conditions[2].mos, 12.0 / 9, 1e-12);
  // The second question.
  EXPECT_NEAR(report.questions[1].conditions[0].mos, 3.0, 1e-12);
  EXPECT_TRUE(std::isnan(report.questions[1].conditions[0].sd) || report.questions[1].conditions[0].sd == 0);
}

TEST(ReviewScore, RatersWhoFailOrSkipTheTrapsAreExcluded) {
  const ScoreReport report = score(acr_kit(), acr_ratings());
  ASSERT_EQ(report.raters.size(), 5u);
  EXPECT_EQ(report.kept(), 3u);
  for (const RaterScore& r : report.raters) {
    if (r.id == "r04") {
      EXPECT_TRUE(r.excluded);
      EXPECT_EQ(r.traps_failed, 1u);
      EXPECT_NE(r.reason.find("answered 5 to trap frozen"), std::string::npos) << r.reason;
    } else if (r.id == "r05") {
      EXPECT_TRUE(r.excluded);
      EXPECT_NE(r.reason.find("no trap"), std::string::npos) << r.reason;
    } else {
      EXPECT_FALSE(r.excluded) << r.id << ": " << r.reason;  // r03's 3 is within 1 of 2
      EXPECT_GT(r.agreement, 0.8) << r.id;
      EXPECT_EQ(r.answers, 9u);
    }
  }
  // r04 disagrees with the panel.
  for (const RaterScore& r : report.raters)
    if (r.id == "r04") {
      EXPECT_LT(r.agreement, 0) << r.agreement;
    }
}

TEST(ReviewScore, PairsAreSignedRankTestsOverRatersWithHolm) {
  const ScoreReport report = score(acr_kit(), acr_ratings());
  const auto& pairs = report.questions[0].pairs;
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].a, "A");
  EXPECT_EQ(pairs[0].b, "B");
  // Per-rater means A - B: 2, 5/3, 5/3, all positive: V = 6. The tie (5/3 twice) rules the
  // exact test out, as in R: sigma^2 = 3*4*7/24 - (2^3-2)/48 = 3.375, z = (6 - 3 - 0.5) / sigma.
  EXPECT_EQ(pairs[0].raters, 3u);
  EXPECT_NEAR(pairs[0].mean_difference, (2.0 + 5.0 / 3 + 5.0 / 3) / 3, 1e-12);
  EXPECT_DOUBLE_EQ(pairs[0].v, 6);
  EXPECT_FALSE(pairs[0].exact);
  const double p_ab = std::erfc(2.5 / std::sqrt(3.375) / std::sqrt(2.0));
  EXPECT_NEAR(pairs[0].p, p_ab, 1e-12);
  // B - C is 4/3 for every rater: sigma^2 = 3.5 - (3^3-3)/48 = 3, the smallest p; Holm
  // multiplies it by 3, and the larger ones (x2, x1) stay below that, so all three get it.
  const double p_bc = std::erfc(2.5 / std::sqrt(3.0) / std::sqrt(2.0));
  EXPECT_NEAR(pairs[2].p, p_bc, 1e-12);
  for (const PairScore& p : pairs) EXPECT_NEAR(p.p_holm, 3 * p_bc, 1e-12);
}

TEST(ReviewScore, JsonHasTheDocumentedShape) {
  const auto doc = nlohmann::json::parse(report_json(score(acr_kit(), acr_ratings())));
  EXPECT_NEAR(doc["conditions"]["A"]["mos"].get<double>(), 40.0 / 9, 1e-9);
  EXPECT_EQ(doc["conditions"]["A"]["n"], 9);
  EXPECT_EQ(doc["conditions"]["A"]["ci95"].size(), 2u);
  ASSERT_EQ(doc["excluded"].size(), 2u);
  EXPECT_EQ(doc["excluded"][0]["rater"], "r04");
  EXPECT_EQ(doc["pairs"].size(), 6u);  // 3 pairs x 2 questions
  EXPECT_EQ(doc["pairs"][0]["question"], "overall");
}

TEST(ReviewScore, AbPreferencesAndTheBinomialTest) {
  KitKey kit;
  kit.design = Design::ab;
  kit.questions = {{"overall", "?"}};
  kit.conditions = {"A", "B"};
  kit.raters = {"r01", "r02", "r03", "r04"};
  kit.clips = {"c0", "c1", "c2"};
  for (std::size_t c = 0; c < 3; ++c)
    for (int side = 0; side < 2; ++side) {
      Stimulus s;
      s.id = (side ? "BA" : "AB") + std::to_string(c);
      s.clip = c;
      s.left = side ? "B" : "A";
      s.right = side ? "A" : "B";
      s.condition = s.left + "|" + s.right;
      kit.stimuli[s.id] = s;
    }
  Stimulus trap;
  trap.id = "T";
  trap.trap = 0;
  trap.condition = "late";
  trap.left = "late";
  trap.right = "A";
  trap.trap_side = "left";
  trap.expected = "right";
  kit.stimuli["T"] = trap;
  std::vector<Rating> ratings;
  // r01-r03 prefer A on every clip, whichever side it is on; r04 prefers the trap.
  for (const std::string rater : {"r01", "r02", "r03", "r04"}) {
    const bool flip = rater == "r02";
    for (std::size_t c = 0; c < 3; ++c) {
      const std::string id = (flip ? "BA" : "AB") + std::to_string(c);
      ratings.push_back({rater, id, "overall", flip ? "right" : "left", 900});
    }
    ratings.push_back({rater, "T", "overall", rater == "r04" ? "left" : (rater == "r03" ? "none" : "right"), 700});
  }
  const ScoreReport report = score(kit, ratings);
  EXPECT_EQ(report.kept(), 3u);
  const QuestionScore& q = report.questions[0];
  EXPECT_EQ(q.conditions[0].name, "A");
  EXPECT_EQ(q.conditions[0].wins, 9u);
  EXPECT_DOUBLE_EQ(q.conditions[0].mos, 1.0);
  EXPECT_DOUBLE_EQ(q.conditions[1].mos, 0.0);
  ASSERT_EQ(q.pairs.size(), 1u);
  EXPECT_EQ(q.pairs[0].prefer_a, 9u);
  EXPECT_EQ(q.pairs[0].prefer_b, 0u);
  EXPECT_NEAR(q.pairs[0].binomial_p, 2.0 / 512, 1e-12);  // binom.test(9, 9)
  // Over raters: each +3, tied: the normal approximation as for B - C above.
  EXPECT_NEAR(q.pairs[0].p, std::erfc(2.5 / std::sqrt(3.0) / std::sqrt(2.0)), 1e-12);
}

}  // namespace
}  // namespace voiceface::review
