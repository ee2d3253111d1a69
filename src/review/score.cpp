#include "review/score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <tuple>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "common/csv.h"
#include "common/error.h"
#include "pipeline/image_io.h"
#include "render/text.h"
#include "review/staged_directory.h"
#include "review/stats.h"

namespace voiceface::review {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string read_whole(const fs::path& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(file_message(path.string(), "cannot read " + what));
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

// ---------------------------------------------------------------- the kit

KitKey read_kit(const fs::path& kit) {
  const fs::path manifest_path = kit / "experimenter" / "kit.json", key_path = kit / "experimenter" / "key.csv";
  std::error_code ec;
  if (!fs::is_directory(kit, ec)) throw InputError(file_message(kit.string(), "no such kit folder"));
  KitKey key;
  try {
    const json manifest = json::parse(read_whole(manifest_path, "the kit's description (is this a review kit?)"));
    if (manifest.value("format", "") != "voiceface review kit")
      throw InputError(file_message(manifest_path.string(), "not a voiceface review kit"));
    key.design = parse_design(manifest.at("design").get<std::string>());
    for (const auto& q : manifest.at("questions")) key.questions.push_back({q.at("id"), q.at("text")});
    for (const auto& c : manifest.at("conditions")) key.conditions.push_back(c.at("name"));
    for (const auto& [rater, order] : manifest.at("orders").items()) key.raters.push_back(rater);
    for (const auto& c : manifest.at("clips")) key.clips.push_back(c.at("name"));
  } catch (const json::exception& e) {
    throw InputError(file_message(manifest_path.string(), std::string("malformed: ") + e.what()));
  } catch (const UsageError& e) {
    throw InputError(file_message(manifest_path.string(), e.what()));
  }
  std::istringstream in(read_whole(key_path, "the key"));
  CsvReader csv(in);
  for (const char* name : {"stimulus", "clip", "condition", "left", "right", "trap", "expected"})
    if (!csv.has_column(name)) throw InputError(file_message(key_path.string(), std::string("line 1: no '") + name + "' column"));
  while (csv.next()) {
    const auto field = [&](const char* name) { return csv.field(name); };
    const long number = csv.line();
    Stimulus s;
    s.id = field("stimulus");
    const std::string clip = field("clip");
    const auto c = std::find(key.clips.begin(), key.clips.end(), clip);
    if (s.id.empty() || c == key.clips.end())
      throw InputError(file_message(key_path.string(), "line " + std::to_string(number) + ": unknown stimulus or clip"));
    s.clip = static_cast<std::size_t>(c - key.clips.begin());
    s.condition = field("condition");
    s.left = field("left");
    s.right = field("right");
    if (field("trap") == "yes") s.trap = 0;
    s.expected = field("expected");
    if (s.trap && key.design == Design::ab) s.trap_side = s.expected == "left" ? "right" : "left";
    key.stimuli[s.id] = s;
  }
  if (key.stimuli.empty()) throw InputError(file_message(key_path.string(), "lists no stimulus"));
  return key;
}

// ---------------------------------------------------------------- the ratings

std::vector<Rating> read_ratings(const KitKey& kit, const std::vector<fs::path>& files) {
  if (files.empty()) throw UsageError("review score needs at least one ratings CSV");
  std::set<std::string> answers;
  for (const ScalePoint& p : answer_scale(kit.design)) answers.insert(p.value);
  std::set<std::string> questions, raters(kit.raters.begin(), kit.raters.end());
  for (const Question& q : kit.questions) questions.insert(q.id);
  std::map<std::string, std::pair<std::string, std::string>> seen;  // rater|stimulus|question -> answer, where
  std::vector<Rating> ratings;
  for (const fs::path& file : files) {
    std::istringstream in(read_whole(file, "the ratings"));
    CsvReader csv(in);
    if (!csv.has_header()) throw InputError(file_message(file.string(), "empty (want rater,stimulus,question,answer,response_ms)"));
    for (const char* name : {"rater", "stimulus", "question", "answer"})
      if (!csv.has_column(name))
        throw InputError(file_message(file.string(), std::string("line 1: no '") + name +
                                                         "' column (want rater,stimulus,question,answer,response_ms)"));
    while (csv.next()) {
      const auto field = [&](const char* name) { return csv.field(name); };
      const long number = csv.line();
      const auto bad = [&](const std::string& why) {
        return InputError(file_message(file.string(), "line " + std::to_string(number) + ": " + why));
      };
      Rating r{field("rater"), field("stimulus"), field("question"), field("answer"), 0};
      if (!raters.count(r.rater)) throw bad("rater '" + r.rater + "' is not one of this kit's (" + kit.raters.front() + " ...)");
      if (!kit.stimuli.count(r.stimulus)) throw bad("stimulus '" + r.stimulus + "' is not in this kit");
      if (!questions.count(r.question)) throw bad("question '" + r.question + "' is not one of this kit's");
      if (!answers.count(r.answer))
        throw bad("answer '" + r.answer + "' is not on the " + std::string(to_string(kit.design)) + " scale");
      const std::string ms = field("response_ms");
      if (!ms.empty()) {
        char* end = nullptr;
        r.response_ms = std::strtod(ms.c_str(), &end);
        if (!end || *end != '\0' || !std::isfinite(r.response_ms)) throw bad("response_ms '" + ms + "' is not a number");
      }
      const std::string where = file.string() + " line " + std::to_string(number);
      const auto [it, fresh] = seen.emplace(r.rater + "|" + r.stimulus + "|" + r.question, std::make_pair(r.answer, where));
      if (!fresh) {
        if (it->second.first != r.answer)
          throw bad(r.rater + " answered " + r.question + " for " + r.stimulus + " twice, differently (" + it->second.first +
                    " at " + it->second.second + ", " + r.answer + " here)");
        continue;
      }
      ratings.push_back(std::move(r));
    }
  }
  return ratings;
}

// ---------------------------------------------------------------- scoring

std::size_t ScoreReport::kept() const {
  return static_cast<std::size_t>(std::count_if(raters.begin(), raters.end(), [](const RaterScore& r) { return !r.excluded; }));
}

namespace {

const std::string kOverall = "overall";

// ab: the item an answer is about, whichever side each condition was on, and the answer
// coded +1 (the pair's first condition), -1 (its second) or 0.
struct AbAnswer {
  std::string first, second;  // the pair in the kit's order
  double code = 0;
};
AbAnswer ab_answer(const KitKey& kit, const Stimulus& s, const std::string& answer) {
  const auto rank = [&](const std::string& name) {
    return std::find(kit.conditions.begin(), kit.conditions.end(), name) - kit.conditions.begin();
  };
  AbAnswer a;
  const bool left_first = rank(s.left) <= rank(s.right);
  a.first = left_first ? s.left : s.right;
  a.second = left_first ? s.right : s.left;
  if (answer == "left") a.code = left_first ? 1 : -1;
  else if (answer == "right") a.code = left_first ? -1 : 1;
  return a;
}

std::string item_of(const KitKey& kit, const Stimulus& s) {
  if (kit.design != Design::ab) return s.id;
  const AbAnswer a = ab_answer(kit, s, "none");
  return std::to_string(s.clip) + "|" + a.first + "|" + a.second;
}

double value_of(const KitKey& kit, const Stimulus& s, const std::string& answer) {
  return kit.design == Design::ab ? ab_answer(kit, s, answer).code : std::stod(answer);
}

}  // namespace

ScoreReport score(const KitKey& kit, const std::vector<Rating>& ratings) {
  ScoreReport report;
  report.design = kit.design;
  // ---- screening
  std::map<std::string, RaterScore> raters;
  for (const Rating& r : ratings) {
    RaterScore& rs = raters[r.rater];
    rs.id = r.rater;
    if (r.question != kOverall) continue;
    const Stimulus& s = kit.stimuli.at(r.stimulus);
    if (!s.trap) {
      ++rs.answers;
      rs.mean_response_ms += r.response_ms;
      continue;
    }
    ++rs.traps;
    const bool failed = kit.design == Design::ab ? r.answer == s.trap_side : std::stoi(r.answer) > 3;
    if (failed) {
      ++rs.traps_failed;
      rs.reason += std::string(rs.reason.empty() ? "" : "; ") + "answered " + r.answer + " to trap " + s.condition + " (" +
                   r.stimulus + ", known answer " + (kit.design == Design::ab ? s.expected : std::string("1-2")) + ")";
    }
  }
  for (auto& [id, rs] : raters) {
    rs.mean_response_ms = rs.answers ? rs.mean_response_ms / static_cast<double>(rs.answers) : kNaN;
    if (rs.traps_failed) rs.excluded = true;
    else if (rs.traps == 0) {
      rs.excluded = true;
      rs.reason = "answered no trap: not screened";
    }
  }
  const auto kept = [&](const std::string& id) { return !raters.at(id).excluded; };

  // ---- per question
  for (const Question& q : kit.questions) {
    QuestionScore qs;
    qs.question = q;
    // The kept raters' answers to regular stimuli, by condition and rater.
    std::map<std::string, std::vector<double>> by_condition;
    std::map<std::string, std::map<std::string, std::vector<double>>> by_rater;  // condition -> rater -> values
    std::map<std::string, std::map<std::string, std::size_t>> ab_counts;         // "a|b" -> a, b, none
    std::map<std::string, std::map<std::string, double>> ab_rater_net;           // "a|b" -> rater -> net
    for (const Rating& r : ratings) {
      if (r.question != q.id || !kept(r.rater)) continue;
      const Stimulus& s = kit.stimuli.at(r.stimulus);
      if (s.trap) continue;
      if (kit.design == Design::ab) {
        const AbAnswer a = ab_answer(kit, s, r.answer);
        const std::string pair = a.first + "|" + a.second;
        ab_counts[pair][a.code > 0 ? "a" : a.code < 0 ? "b" : "none"]++;
        ab_rater_net[pair][r.rater] += a.code;
        for (const std::string& side : {a.first, a.second}) {
          const double share = a.code == 0 ? 0.5 : ((side == a.first) == (a.code > 0) ? 1.0 : 0.0);
          by_condition[side].push_back(share);
          by_rater[side][r.rater].push_back(share);
        }
      } else {
        const double v = std::stod(r.answer);
        by_condition[s.condition].push_back(v);
        by_rater[s.condition][r.rater].push_back(v);
      }
    }
    for (const std::string& name : kit.conditions) {
      ConditionScore cs;
      cs.name = name;
      const std::vector<double>& values = by_condition[name];
      cs.raters = by_rater[name].size();
      if (kit.design == Design::ab) {
        cs.n = values.size();
        double successes = 0;
        for (const double v : values) {
          successes += v;
          (v == 1 ? cs.wins : v == 0 ? cs.losses : cs.ties)++;
        }
        cs.mos = cs.n ? successes / static_cast<double>(cs.n) : kNaN;
        cs.sd = kNaN;
        std::tie(cs.ci_low, cs.ci_high) = wilson_interval(successes, static_cast<double>(cs.n));
      } else {
        const Summary s = summarize(values);
        cs.n = s.n;
        cs.mos = s.mean;
        cs.sd = s.sd;
        cs.ci_low = s.ci_low;
        cs.ci_high = s.ci_high;
      }
      qs.conditions.push_back(cs);
    }
    // Pairs, in the kit's order.
    std::vector<double> p_wilcoxon, p_binomial;
    for (std::size_t i = 0; i < kit.conditions.size(); ++i)
      for (std::size_t j = i + 1; j < kit.conditions.size(); ++j) {
        PairScore ps;
        ps.a = kit.conditions[i];
        ps.b = kit.conditions[j];
        std::vector<double> differences;
        if (kit.design == Design::ab) {
          const std::string pair = ps.a + "|" + ps.b;
          ps.prefer_a = ab_counts[pair]["a"];
          ps.prefer_b = ab_counts[pair]["b"];
          ps.no_preference = ab_counts[pair]["none"];
          for (const auto& [rater, net] : ab_rater_net[pair]) differences.push_back(net);
          ps.binomial_p = binomial_two_sided(ps.prefer_a, ps.prefer_a + ps.prefer_b);
          p_binomial.push_back(ps.binomial_p);
        } else {
          for (const auto& [rater, a_values] : by_rater[ps.a]) {
            const auto b = by_rater[ps.b].find(rater);
            if (b == by_rater[ps.b].end()) continue;
            const auto mean = [](const std::vector<double>& v) {
              double sum = 0;
              for (const double x : v) sum += x;
              return sum / static_cast<double>(v.size());
            };
            differences.push_back(mean(a_values) - mean(b->second));
          }
        }
        ps.raters = differences.size();
        double sum = 0;
        for (const double d : differences) sum += d;
        ps.mean_difference = differences.empty() ? kNaN : sum / static_cast<double>(differences.size());
        const SignedRank w = wilcoxon_signed_rank(differences);
        ps.v = w.v;
        ps.p = w.p;
        ps.exact = w.exact;
        p_wilcoxon.push_back(w.p);
        qs.pairs.push_back(ps);
      }
    const std::vector<double> adjusted = holm(p_wilcoxon), adjusted_binomial = holm(p_binomial);
    for (std::size_t i = 0; i < qs.pairs.size(); ++i) {
      qs.pairs[i].p_holm = adjusted[i];
      if (kit.design == Design::ab) qs.pairs[i].binomial_p_holm = adjusted_binomial[i];
    }
    report.questions.push_back(std::move(qs));
  }

  // ---- agreement with the panel, on `overall`
  std::map<std::string, std::map<std::string, double>> answers;  // rater -> item -> value
  for (const Rating& r : ratings) {
    if (r.question != kOverall) continue;
    const Stimulus& s = kit.stimuli.at(r.stimulus);
    if (s.trap) continue;
    answers[r.rater][item_of(kit, s)] = value_of(kit, s, r.answer);
  }
  for (auto& [id, rs] : raters) {
    std::vector<double> mine, panel;
    for (const auto& [item, value] : answers[id]) {
      double sum = 0;
      int count = 0;
      for (const auto& [other, their] : answers) {
        if (other == id || !kept(other)) continue;
        if (const auto it = their.find(item); it != their.end()) {
          sum += it->second;
          ++count;
        }
      }
      if (count == 0) continue;
      mine.push_back(value);
      panel.push_back(sum / count);
    }
    rs.agreement = pearson(mine, panel);
    report.raters.push_back(rs);
  }
  return report;
}

// ---------------------------------------------------------------- outputs

namespace {

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string fixed(double v, int digits = 2) {
  if (!std::isfinite(v)) return "n/a";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

std::string p_text(double p) {
  if (!std::isfinite(p)) return "n/a";
  char text[32];
  if (p < 0.001) std::snprintf(text, sizeof text, "%.1e", p);
  else std::snprintf(text, sizeof text, "%.3f", p);
  return text;
}

json question_json(const ScoreReport& report, const QuestionScore& qs) {
  json conditions = json::object();
  for (const ConditionScore& c : qs.conditions) {
    json entry{{"n", c.n}, {"raters", c.raters}, {"ci95", {number_or_null(c.ci_low), number_or_null(c.ci_high)}}};
    if (report.design == Design::ab) {
      entry["preference"] = number_or_null(c.mos);
      entry["wins"] = c.wins;
      entry["losses"] = c.losses;
      entry["ties"] = c.ties;
    } else {
      entry["mos"] = number_or_null(c.mos);
      entry["sd"] = number_or_null(c.sd);
    }
    conditions[c.name] = entry;
  }
  json pairs = json::array();
  for (const PairScore& p : qs.pairs) {
    json entry{{"a", p.a},
               {"b", p.b},
               {"question", qs.question.id},
               {"test", "wilcoxon signed-rank over raters"},
               {"raters", p.raters},
               {"mean_difference", number_or_null(p.mean_difference)},
               {"v", p.v},
               {"exact", p.exact},
               {"p", p.p},
               {"p_holm", p.p_holm},
               {"differ", p.p_holm < 0.05}};
    if (report.design == Design::ab) {
      entry["prefer_a"] = p.prefer_a;
      entry["prefer_b"] = p.prefer_b;
      entry["no_preference"] = p.no_preference;
      entry["binomial_p"] = p.binomial_p;
      entry["binomial_p_holm"] = p.binomial_p_holm;
      entry["differ"] = p.binomial_p_holm < 0.05;
    }
    pairs.push_back(entry);
  }
  return {{"conditions", conditions}, {"pairs", pairs}};
}

// A bar per condition with its 95% interval, drawn with OpenCV as the project's plots are.
cv::Mat bar_chart(const ScoreReport& report, const QuestionScore& qs) {
  const bool ab = report.design == Design::ab;
  const int bars = static_cast<int>(qs.conditions.size());
  const int left = 80, right = 30, top = 60, bottom = 70, slot = 120;
  const int width = left + right + std::max(2, bars) * slot, height = 460;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const double low = ab ? 0 : 1, high = ab ? 1 : 5;
  const int plot_h = height - top - bottom;
  const auto y_of = [&](double v) { return top + static_cast<int>(std::lround((high - v) / (high - low) * plot_h)); };
  const cv::Scalar ink(40, 40, 40), grid(225, 225, 225), bar(214, 142, 47), whisker(30, 30, 30);
  for (int t = 0; t <= 4; ++t) {
    const double v = low + (high - low) * t / 4.0;
    const int y = y_of(v);
    cv::line(image, {left, y}, {width - right, y}, grid, 1, cv::LINE_AA);
    render::draw_text(image, fixed(v, ab ? 2 : 0), cv::Rect(0, y - 10, left - 10, 20), ink, render::Align::right, 0.6);
  }
  cv::line(image, {left, top}, {left, top + plot_h}, ink, 1, cv::LINE_AA);
  const std::string title = (ab ? "Preference share (95% CI): " : "MOS (95% CI): ") + qs.question.id;
  render::draw_text(image, title, cv::Rect(left, 10, width - left - right, 34), ink, render::Align::left, 0.9);
  for (int i = 0; i < bars; ++i) {
    const ConditionScore& c = qs.conditions[static_cast<std::size_t>(i)];
    const int x0 = left + i * slot + 25, x1 = left + (i + 1) * slot - 25, xm = (x0 + x1) / 2;
    if (std::isfinite(c.mos)) {
      cv::rectangle(image, cv::Point(x0, y_of(c.mos)), cv::Point(x1, y_of(low)), bar, cv::FILLED);
      if (std::isfinite(c.ci_low) && std::isfinite(c.ci_high)) {
        const int y_lo = y_of(std::clamp(c.ci_low, low, high)), y_hi = y_of(std::clamp(c.ci_high, low, high));
        cv::line(image, {xm, y_lo}, {xm, y_hi}, whisker, 2, cv::LINE_AA);
        cv::line(image, {xm - 12, y_lo}, {xm + 12, y_lo}, whisker, 2, cv::LINE_AA);
        cv::line(image, {xm - 12, y_hi}, {xm + 12, y_hi}, whisker, 2, cv::LINE_AA);
      }
      const double label_at = std::isfinite(c.ci_high) ? std::max(c.mos, std::min(c.ci_high, high)) : c.mos;
      render::draw_text(image, fixed(c.mos), cv::Rect(x0 - 10, y_of(label_at) - 24, x1 - x0 + 20, 18), ink,
                        render::Align::centre, 0.55);
    }
    render::draw_text(image, c.name, cv::Rect(left + i * slot + 4, top + plot_h + 10, slot - 8, 24), ink,
                      render::Align::centre, 0.7);
    render::draw_text(image, "n=" + std::to_string(c.n), cv::Rect(left + i * slot + 4, top + plot_h + 38, slot - 8, 18),
                      cv::Scalar(110, 110, 110), render::Align::centre, 0.5);
  }
  return image;
}

}  // namespace

std::string report_json(const ScoreReport& report) {
  json doc;
  doc["design"] = to_string(report.design);
  const QuestionScore& overall = report.questions.front();
  doc["conditions"] = question_json(report, overall)["conditions"];
  doc["pairs"] = json::array();
  doc["questions"] = json::object();
  for (const QuestionScore& qs : report.questions) {
    const json q = question_json(report, qs);
    doc["questions"][qs.question.id] = q;
    for (const auto& p : q["pairs"]) doc["pairs"].push_back(p);
  }
  doc["excluded"] = json::array();
  doc["raters"] = json::array();
  for (const RaterScore& r : report.raters) {
    if (r.excluded) doc["excluded"].push_back({{"rater", r.id}, {"reason", r.reason}});
    doc["raters"].push_back({{"rater", r.id},
                             {"excluded", r.excluded},
                             {"answers", r.answers},
                             {"traps", r.traps},
                             {"traps_failed", r.traps_failed},
                             {"agreement", number_or_null(r.agreement)},
                             {"mean_response_ms", number_or_null(r.mean_response_ms)}});
  }
  doc["kept"] = report.kept();
  return doc.dump(2) + "\n";
}

std::string report_markdown(const ScoreReport& report, const KitKey& kit, const std::vector<fs::path>& files) {
  const bool ab = report.design == Design::ab;
  std::string md = "# Impression test: results\n\n";
  md += "Design: " + std::string(report.design == Design::acr ? "ACR" : report.design == Design::dcr ? "DCR (side by side with the reference)" : "pair comparison (A/B)") +
        ", ITU-T P.910. " + std::to_string(files.size()) + " ratings files, " + std::to_string(report.raters.size()) +
        " raters, **" + std::to_string(report.kept()) + " kept** after screening.\n\n";
  md += "## Screening\n\n";
  md += ab ? "A rater who preferred a trap's side" : "A rater who answered a trap more than 1 away from its known 1-2 (4 or 5)";
  md += " is excluded, and so is one who answered no trap (not screened).\n\n";
  bool any = false;
  for (const RaterScore& r : report.raters)
    if (r.excluded) {
      if (!any) md += "| excluded rater | why |\n|---|---|\n";
      any = true;
      md += "| " + r.id + " | " + r.reason + " |\n";
    }
  if (!any) md += "No rater was excluded.\n";
  md += "\n";
  for (const QuestionScore& qs : report.questions) {
    md += "## `" + qs.question.id + "`: " + qs.question.text + "\n\n";
    md += "![" + qs.question.id + "](mos-" + qs.question.id + ".png)\n\n";
    if (ab) {
      md += "| condition | comparisons | preferred | not preferred | no preference | share (ties as halves) | 95% CI (Wilson) |\n|---|---|---|---|---|---|---|\n";
      for (const ConditionScore& c : qs.conditions)
        md += "| " + c.name + " | " + std::to_string(c.n) + " | " + std::to_string(c.wins) + " | " + std::to_string(c.losses) +
              " | " + std::to_string(c.ties) + " | " + fixed(c.mos) + " | " + fixed(c.ci_low) + " - " + fixed(c.ci_high) + " |\n";
      md += "\n| A | B | prefer A | prefer B | none | binomial p | Holm | Wilcoxon p (over raters) | Holm | differ |\n|---|---|---|---|---|---|---|---|---|---|\n";
      for (const PairScore& p : qs.pairs)
        md += "| " + p.a + " | " + p.b + " | " + std::to_string(p.prefer_a) + " | " + std::to_string(p.prefer_b) + " | " +
              std::to_string(p.no_preference) + " | " + p_text(p.binomial_p) + " | " + p_text(p.binomial_p_holm) + " | " +
              p_text(p.p) + " | " + p_text(p.p_holm) + " | " + (p.binomial_p_holm < 0.05 ? "**yes**" : "no") + " |\n";
    } else {
      md += "| condition | n | raters | MOS | 95% CI | SD |\n|---|---|---|---|---|---|\n";
      for (const ConditionScore& c : qs.conditions)
        md += "| " + c.name + " | " + std::to_string(c.n) + " | " + std::to_string(c.raters) + " | " + fixed(c.mos) + " | " +
              fixed(c.ci_low) + " - " + fixed(c.ci_high) + " | " + fixed(c.sd) + " |\n";
      md += "\n| A | B | raters | mean A - B | V | p | Holm | differ |\n|---|---|---|---|---|---|---|---|\n";
      for (const PairScore& p : qs.pairs)
        md += "| " + p.a + " | " + p.b + " | " + std::to_string(p.raters) + " | " + fixed(p.mean_difference) + " | " +
              fixed(p.v, 1) + " | " + p_text(p.p) + (p.exact ? "" : " (normal approx.)") + " | " + p_text(p.p_holm) + " | " +
              (p.p_holm < 0.05 ? "**yes**" : "no") + " |\n";
    }
    md += "\n";
  }
  md += "## Raters\n\n| rater | answers | traps (failed) | agreement with the panel (r) | mean response | kept |\n|---|---|---|---|---|---|\n";
  for (const RaterScore& r : report.raters)
    md += "| " + r.id + " | " + std::to_string(r.answers) + " | " + std::to_string(r.traps) + " (" +
          std::to_string(r.traps_failed) + ") | " + fixed(r.agreement) + " | " +
          (std::isfinite(r.mean_response_ms) ? fixed(r.mean_response_ms / 1000.0, 1) + " s" : std::string("n/a")) + " | " +
          (r.excluded ? "no" : "yes") + " |\n";
  md += "\n## Methods\n\n";
  md += ab ? "- Preference share: (times preferred + no-preference answers / 2) / comparisons, pooled over the kept raters; 95% Wilson interval.\n"
             "- Pairs: an exact two-sided binomial test of the preferences for A against those for B (no-preference answers left out), and a "
             "Wilcoxon signed-rank test over raters of each rater's preferences for A minus those for B; both Holm-corrected over the pairs of a question.\n"
           : "- MOS: the mean of the kept raters' ratings of a condition (all clips), with the 95% confidence interval mean +- t(0.975, n-1) SD / sqrt(n) "
             "(ITU-T P.910); SD is the sample standard deviation.\n"
             "- Pairs: a two-sided Wilcoxon signed-rank test over raters of each rater's mean rating of A minus B (exact when there are "
             "fewer than 50 non-zero differences and no ties; otherwise the normal approximation with tie and continuity corrections, "
             "as R's wilcox.test), Holm-corrected over the pairs of a question; \"differ\" means the corrected p is below 0.05.\n";
  md += "- Agreement: Pearson's r between a rater's `overall` answers and the mean of the other kept raters on the same items"
        + std::string(ab ? " (answers coded +1 / 0 / -1 for the pair's first / no / second condition)" : "") +
        "; low values point at raters who did not follow the task.\n";
  md += "- Kit: " + std::to_string(kit.stimuli.size()) + " stimuli, " + std::to_string(kit.conditions.size()) + " conditions, " +
        std::to_string(kit.clips.size()) + " clips, " + std::to_string(kit.raters.size()) + " prepared sequences.\n";
  return md;
}

std::string run_review_score(const ScoreOptions& options, ProgressSink& progress) {
  if (options.kit.empty()) throw UsageError("review score needs --kit KIT");
  if (options.out_dir.empty()) throw UsageError("review score needs -o REPORT_DIR");
  const Overwrite overwrite = options.overwrite ? Overwrite::allow : Overwrite::refuse;
  check_folder_output(options.out_dir, overwrite);
  if (!options.json.empty()) check_outputs({{options.out_dir, true}, {options.json, false}}, overwrite);
  const KitKey kit = read_kit(options.kit);
  progress.begin("review score", static_cast<long>(options.ratings.size()));
  const std::vector<Rating> ratings = read_ratings(kit, options.ratings);
  progress.advance(static_cast<long>(options.ratings.size()));
  progress.end();
  if (ratings.empty()) throw InputError(file_message(options.ratings.front().string(), "holds no ratings"));
  const ScoreReport report = score(kit, ratings);
  if (report.kept() == 0) progress.note("every rater was excluded: the report has no scores");

  StagedDirectory out(options.out_dir, overwrite);
  for (const QuestionScore& qs : report.questions)
    write_image(bar_chart(report, qs), out.path() / ("mos-" + qs.question.id + ".png"), Overwrite::allow);
  write_file(out.path() / "report.md", report_markdown(report, kit, options.ratings), options.out_dir / "report.md");
  const std::string json_text = report_json(report);
  write_file(out.path() / "report.json", json_text, options.out_dir / "report.json");
  std::optional<AtomicOutput> json_file;
  if (!options.json.empty()) {
    json_file.emplace(options.json, overwrite);
    write_file(json_file->temp_path(), json_text, options.json);
  }
  out.commit();
  if (json_file) json_file->commit();
  return (options.out_dir / "report.md").string();
}

}  // namespace voiceface::review
