// The design of a kit: every rater sees every stimulus of their design once, positions
// are balanced over raters (Latin square), no clip comes twice in a row, traps are in
// every sequence, ab shows every pair in both orders, and a seed gives the same plan.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "common/error.h"
#include "review/design.h"

namespace voiceface::review {
namespace {

std::vector<Clip> clips(int n) {
  std::vector<Clip> list;
  for (int i = 0; i < n; ++i) list.push_back({"clip" + std::to_string(i) + ".wav", "clip.wav", "clip.csv"});
  return list;
}

PlanOptions options(Design design, int n_clips, std::vector<std::string> conditions, std::vector<std::string> traps,
                    int raters, std::uint64_t seed = 1) {
  PlanOptions o;
  o.design = design;
  o.clips = clips(n_clips);
  for (const auto& c : conditions) o.conditions.push_back(parse_condition(c, "--condition", false));
  for (const auto& t : traps) o.traps.push_back(parse_condition(t, "--trap", true));
  o.raters = raters;
  o.seed = seed;
  return o;
}

void expect_no_clip_twice_in_a_row(const Plan& plan) {
  for (std::size_t r = 0; r < plan.orders.size(); ++r)
    for (std::size_t p = 0; p + 1 < plan.orders[r].size(); ++p)
      EXPECT_NE(plan.stimuli[plan.orders[r][p]].clip, plan.stimuli[plan.orders[r][p + 1]].clip)
          << plan.rater_ids[r] << " positions " << p + 1 << " and " << p + 2;
}

void expect_traps_everywhere(const Plan& plan) {
  std::set<std::size_t> trap_slots(plan.trap_positions.begin(), plan.trap_positions.end());
  ASSERT_EQ(trap_slots.size(), plan.options.traps.size());
  for (std::size_t r = 0; r < plan.orders.size(); ++r) {
    std::set<std::size_t> traps_seen;
    for (std::size_t p = 0; p < plan.orders[r].size(); ++p) {
      const Stimulus& s = plan.stimuli[plan.orders[r][p]];
      EXPECT_EQ(s.trap.has_value(), trap_slots.count(p) > 0) << plan.rater_ids[r] << " position " << p + 1;
      if (s.trap) traps_seen.insert(*s.trap);
    }
    EXPECT_EQ(traps_seen.size(), plan.options.traps.size()) << plan.rater_ids[r] << " misses a trap";
  }
}

TEST(ReviewDesign, WilliamsRows) {
  EXPECT_EQ(williams_row(4), (std::vector<std::size_t>{0, 1, 3, 2}));
  EXPECT_EQ(williams_row(5), (std::vector<std::size_t>{0, 1, 4, 2, 3}));
  EXPECT_EQ(williams_row(1), (std::vector<std::size_t>{0}));
}

TEST(ReviewDesign, AcrIsBalancedOverRatersAndSeparatesClips) {
  const Plan plan = plan_kit(options(Design::acr, 5, {"a=truth", "b=model:", "c=loudness", "d=still"},
                                     {"late=offset:+300", "frozen=still"}, 8));
  ASSERT_EQ(plan.stimuli.size(), 5u * 4 + 2);
  ASSERT_EQ(plan.orders.size(), 8u);
  EXPECT_EQ(plan.rater_ids.front(), "r01");
  EXPECT_EQ(plan.rater_ids.back(), "r08");
  // Every rater rates every clip x condition once, plus each trap.
  for (const auto& order : plan.orders) {
    ASSERT_EQ(order.size(), 22u);
    EXPECT_EQ(std::set<std::size_t>(order.begin(), order.end()).size(), 22u);
  }
  // Each condition equally often at each position: twice over 8 raters, and once over
  // each 4 consecutive raters.
  for (std::size_t p = 0; p < 22; ++p) {
    if (std::count(plan.trap_positions.begin(), plan.trap_positions.end(), p)) continue;
    for (std::size_t group = 0; group < 2; ++group) {
      std::map<std::string, int> count;
      for (std::size_t r = group * 4; r < group * 4 + 4; ++r) count[plan.stimuli[plan.orders[r][p]].condition]++;
      EXPECT_EQ(count.size(), 4u) << "position " << p + 1 << ", raters " << group * 4 + 1 << "-" << group * 4 + 4;
      for (const auto& [condition, n] : count) EXPECT_EQ(n, 1) << condition << " at position " << p + 1;
    }
  }
  expect_no_clip_twice_in_a_row(plan);
  expect_traps_everywhere(plan);
  // Traps are not at the very start, and their answer is known.
  EXPECT_GT(plan.trap_positions.front(), 0u);
  for (const Stimulus& s : plan.stimuli) {
    if (s.trap) {
      EXPECT_EQ(s.expected, "1-2");
    }
  }
}

TEST(ReviewDesign, StimulusNamesSayNothing) {
  const Plan plan = plan_kit(options(Design::acr, 6, {"a=truth", "b=model:", "c=loudness"}, {}, 3));
  // Names are s001.. in one sequence, but the conditions behind consecutive names are
  // mixed: not all of one condition first.
  std::vector<std::string> by_name;
  for (const Stimulus& s : plan.stimuli) by_name.push_back(s.condition);
  EXPECT_EQ(plan.stimuli.front().id, "s001");
  EXPECT_EQ(plan.stimuli.back().id, "s018");
  int changes = 0;
  for (std::size_t i = 1; i < by_name.size(); ++i) changes += by_name[i] != by_name[i - 1];
  EXPECT_GT(changes, 6) << "the names run through the conditions in blocks";
}

TEST(ReviewDesign, TheSameSeedGivesTheSamePlan) {
  const auto o = options(Design::acr, 4, {"a=truth", "b=model:"}, {"t=still"}, 4, 42);
  const Plan one = plan_kit(o), two = plan_kit(o);
  EXPECT_EQ(one.orders, two.orders);
  for (std::size_t i = 0; i < one.stimuli.size(); ++i) {
    EXPECT_EQ(one.stimuli[i].condition, two.stimuli[i].condition);
    EXPECT_EQ(one.stimuli[i].clip, two.stimuli[i].clip);
  }
  auto other = o;
  other.seed = 43;
  EXPECT_NE(plan_kit(other).orders, one.orders);
}

TEST(ReviewDesign, AbShowsEveryPairInBothOrdersAcrossRaters) {
  const Plan plan = plan_kit(options(Design::ab, 4, {"a=truth", "b=model:", "c=loudness"}, {"late=offset:+300"}, 6));
  ASSERT_EQ(plan.cells.size(), 3u);  // a|b, a|c, b|c
  // Stimuli: clips x pairs x both sides, and the trap on both sides.
  EXPECT_EQ(plan.stimuli.size(), 4u * 3 * 2 + 2);
  std::map<std::string, std::map<std::string, int>> sides;  // clip|pair -> "a|b" or "b|a" -> count
  for (std::size_t r = 0; r < plan.orders.size(); ++r) {
    std::set<std::string> units;
    for (std::size_t i : plan.orders[r]) {
      const Stimulus& s = plan.stimuli[i];
      if (s.trap) {
        EXPECT_EQ(s.expected, s.trap_side == "left" ? "right" : "left");
        EXPECT_EQ(s.trap_side == "left" ? s.left : s.right, "late");
        continue;
      }
      const std::string unit = std::to_string(s.clip) + "|" + plan.cells[s.cell];
      EXPECT_TRUE(units.insert(unit).second) << plan.rater_ids[r] << " sees " << unit << " twice";
      sides[unit][s.left + "|" + s.right]++;
    }
    EXPECT_EQ(units.size(), 12u);
  }
  for (const auto& [unit, orders] : sides) {
    ASSERT_EQ(orders.size(), 2u) << unit << " is shown in one order only";
    for (const auto& [order, n] : orders) EXPECT_EQ(n, 3) << unit << " " << order;
  }
  // The trap is seen on both sides across raters.
  std::set<std::string> trap_sides;
  for (const auto& order : plan.orders)
    for (std::size_t i : order)
      if (plan.stimuli[i].trap) trap_sides.insert(plan.stimuli[i].trap_side);
  EXPECT_EQ(trap_sides.size(), 2u);
  // Each pair once at each position over every 3 consecutive raters.
  for (std::size_t p = 0; p < plan.orders[0].size(); ++p) {
    if (std::count(plan.trap_positions.begin(), plan.trap_positions.end(), p)) continue;
    std::set<std::size_t> cells;
    for (std::size_t r = 0; r < 3; ++r) cells.insert(plan.stimuli[plan.orders[r][p]].cell);
    EXPECT_EQ(cells.size(), 3u) << "position " << p + 1;
  }
  expect_no_clip_twice_in_a_row(plan);
  expect_traps_everywhere(plan);
}

TEST(ReviewDesign, DcrPutsTheReferenceLeft) {
  const Plan plan = plan_kit(options(Design::dcr, 3, {"a=model:", "b=loudness"}, {"t=still"}, 2));
  for (const Stimulus& s : plan.stimuli) {
    EXPECT_EQ(s.left, "reference");
    EXPECT_EQ(s.right, s.condition);
  }
  expect_no_clip_twice_in_a_row(plan);
}

TEST(ReviewDesign, BadDesignsAreUsageErrors) {
  EXPECT_THROW(plan_kit(options(Design::acr, 1, {"a=truth"}, {}, 2)), UsageError);
  EXPECT_THROW(plan_kit(options(Design::ab, 3, {"a=truth"}, {}, 2)), UsageError);
  EXPECT_THROW(plan_kit(options(Design::acr, 3, {"a=truth", "a=still"}, {}, 2)), UsageError);
  EXPECT_THROW(plan_kit(options(Design::acr, 3, {"a=truth"}, {"a=still"}, 2)), UsageError);
  EXPECT_THROW(plan_kit(options(Design::acr, 3, {}, {}, 2)), UsageError);
  EXPECT_THROW(plan_kit(options(Design::acr, 3, {"a=truth"}, {}, 0)), UsageError);
  EXPECT_THROW(parse_condition("truth", "--condition", false), UsageError);
  EXPECT_THROW(parse_condition("a=whatever", "--condition", false), UsageError);
  EXPECT_THROW(parse_condition("a b=truth", "--condition", false), UsageError);
  EXPECT_THROW(parse_condition("a=offset:+300", "--condition", false), UsageError);
  EXPECT_THROW(parse_condition("a=offset:soon", "--trap", true), UsageError);
  EXPECT_THROW(parse_condition("a=offset:0", "--trap", true), UsageError);
  EXPECT_THROW(parse_question("fit"), UsageError);
  EXPECT_THROW(parse_design("mos"), UsageError);
}

TEST(ReviewDesign, SourceSpecs) {
  const Condition late = parse_condition("late=offset:+300", "--trap", true);
  EXPECT_EQ(late.source.kind, SourceSpec::Kind::model);
  EXPECT_TRUE(late.source.path.empty());
  EXPECT_EQ(late.source.offset_ms, 300);
  const Condition early = parse_condition("early=offset:-200:truth", "--trap", true);
  EXPECT_EQ(early.source.kind, SourceSpec::Kind::truth);
  EXPECT_EQ(early.source.offset_ms, -200);
  EXPECT_NE(early.source.key(), parse_source("truth", "x", false).key());
  const Condition model = parse_condition("cnn=model:runs/cnn.vfm", "--condition", false);
  EXPECT_EQ(model.source.path, "runs/cnn.vfm");
  EXPECT_EQ(parse_condition("t=tracks:dir", "--condition", false).source.kind, SourceSpec::Kind::tracks);
}

}  // namespace
}  // namespace voiceface::review
