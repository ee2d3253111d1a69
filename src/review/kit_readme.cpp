#include "review/kit_readme.h"

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace voiceface::review {

std::string describe_source(const SourceSpec& source) {
  std::string text;
  switch (source.kind) {
    case SourceSpec::Kind::truth: text = "the clip's own OpenFace track (measured on the video of the take)"; break;
    case SourceSpec::Kind::model:
      text = source.path.empty() ? "the built-in model's prediction" : "the prediction of model " + source.path.string();
      break;
    case SourceSpec::Kind::tracks: text = "precomputed tracks from " + source.path.string() + " (CLIP-NAME.csv)"; break;
    case SourceSpec::Kind::loudness:
      text = "loudness lip sync: AU25/AU26 from the audio's RMS envelope, smile neutral (the low anchor)";
      break;
    case SourceSpec::Kind::still: text = "the neutral face: no mouth or cheek motion"; break;
  }
  if (source.offset_ms != 0) {
    char shift[96];
    std::snprintf(shift, sizeof shift, ", with the audio %d ms %s", std::abs(source.offset_ms),
                  source.offset_ms > 0 ? "late (the face ahead of the voice)" : "early");
    text += shift;
  }
  return text;
}

namespace {

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

std::string minutes_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f min", s / 60.0);
  return text;
}

std::string design_words(Design design) {
  switch (design) {
    case Design::acr:
      return "ACR (absolute category rating, ITU-T P.910): one face per clip, rated on the 5-point scale "
             "5 Excellent, 4 Good, 3 Fair, 2 Poor, 1 Bad.";
    case Design::dcr:
      return "DCR (degradation category rating, ITU-T P.910), side by side: the reference (the clip's own "
             "OpenFace track) always on the left, labelled \"reference\", the condition on the right, rated "
             "5 Imperceptible, 4 Perceptible but not annoying, 3 Slightly annoying, 2 Annoying, 1 Very annoying.";
    case Design::ab:
      return "Pair comparison (A/B, ITU-T P.910 PC): two conditions side by side, unlabelled, answered left, "
             "right or no preference. Every pair of conditions is rendered in both orders; a rater sees each "
             "clip and pair once, and across raters every pair is seen in both orders.";
  }
  return "";
}

}  // namespace

std::string kit_readme(const ReadmeFacts& f) {
  const Plan& plan = f.plan;
  const PlanOptions& o = plan.options;
  const std::size_t per_rater = plan.orders.empty() ? 0 : plan.orders.front().size();
  const std::size_t k = plan.cells.size();
  std::size_t traps = 0;
  for (const Stimulus& s : plan.stimuli) traps += s.trap ? 1 : 0;
  double clip_minutes = 0;
  for (std::size_t i : plan.orders.front()) clip_minutes += f.clip_seconds[plan.stimuli[i].clip];
  const double session = clip_minutes + static_cast<double>(per_rater) * (2.0 + 6.0 * static_cast<double>(f.questions.size()));

  std::string md;
  md += "# Impression test kit (experimenter's copy)\n\n";
  md += "Built by `voiceface review build`. **Give raters the folder `raters/` only**: this folder "
        "(`experimenter/`) holds the key that says which stimulus shows which condition.\n\n";

  md += "## What was built\n\n";
  md += "- Design: " + design_words(o.design) + "\n";
  md += "- " + std::to_string(o.clips.size()) + " clips, " + std::to_string(o.conditions.size()) + " conditions" +
        (o.design == Design::ab ? " (" + std::to_string(k) + " pairs)" : std::string()) + ", " +
        std::to_string(o.traps.size()) + " traps: " + std::to_string(plan.stimuli.size()) + " stimuli (" +
        std::to_string(traps) + " of them traps) in `raters/stimuli/`.\n";
  md += "- " + std::to_string(plan.rater_ids.size()) + " rater sequences (`" + plan.rater_ids.front() + "` ... `" +
        plan.rater_ids.back() + "`), " + std::to_string(per_rater) + " stimuli each (" +
        std::to_string(per_rater - o.traps.size()) + " rated for the analysis and " + std::to_string(o.traps.size()) +
        " traps); seed " + std::to_string(o.seed) + " (the same command and seed build the same kit).\n";
  md += "- Questions (the first is `overall`, the one traps are scored on):\n";
  for (const Question& q : f.questions) md += "  - `" + q.id + "`: " + q.text + "\n";
  md += "- Every stimulus is rendered with the same settings: face " + f.settings["face_size"].get<std::string>() +
        ", frame " + f.settings["frame_size"].get<std::string>() + ", " + f.settings["fps"].get<std::string>() +
        " fps, style " + f.settings["style"].get<std::string>() + ", H.264 (libx264, yuv420p 8-bit, crf " +
        std::to_string(f.settings["crf"].get<int>()) + ", preset " + f.settings["preset"].get<std::string>() +
        ") and AAC of the clip's own audio, index at the front (faststart). Only AU06, AU12, AU25 and AU26 "
        "move the face; brows rest and the eyes blink on the same procedural schedule in every stimulus, so "
        "conditions differ only in the mouth and the smile.\n\n";

  md += "### Conditions\n\n| name | source | what it shows |\n|---|---|---|\n";
  for (const Condition& c : o.conditions) md += "| " + c.name + " | `" + c.source.text + "` | " + describe_source(c.source) + " |\n";
  if (o.design == Design::dcr) md += "| (reference) | `truth` | the left face of every stimulus: " + describe_source(parse_source("truth", "", false)) + " |\n";
  if (!o.traps.empty()) {
    md += "\n### Traps\n\nKnown answers, mixed into every sequence at positions " ;
    for (std::size_t i = 0; i < plan.trap_positions.size(); ++i)
      md += (i ? ", " : "") + std::to_string(plan.trap_positions[i] + 1);
    md += " (the same positions for every rater; which trap stands where varies).\n\n";
    md += "| trap | source | shows | stimulus | clip | right answer on `overall` |\n|---|---|---|---|---|---|\n";
    for (const Stimulus& s : plan.stimuli) {
      if (!s.trap) continue;
      const Condition& t = o.traps[*s.trap];
      md += "| " + t.name + " | `" + t.source.text + "` | " + describe_source(t.source) +
            (o.design == Design::ab ? " (on the " + s.trap_side + ", against " + o.conditions.front().name + ")" : std::string()) +
            " | " + s.id + " | " + o.clips[s.clip].name + " | " +
            (o.design == Design::ab ? s.expected : std::string("1 or 2")) + " |\n";
    }
  }
  md += "\n### Clips\n\n| clip | duration |\n|---|---|\n";
  for (std::size_t c = 0; c < o.clips.size(); ++c) md += "| " + o.clips[c].name + " | " + seconds_text(f.clip_seconds[c]) + " |\n";

  md += "\n## Files\n\n";
  md += "- `raters/index.html`: the page, with every rater's sequence inside it (no network, no libraries).\n";
  md += "- `raters/stimuli/s*.mp4`: the stimuli, named in a random order; their names, metadata and the page "
        "say nothing of condition, model or clip, and all of them carry the same modification time.\n";
  md += "- `experimenter/key.csv`: `stimulus,clip,condition,left,right,trap,expected` (dcr: left is the "
        "reference; ab: left and right are the conditions on each side, `condition` is `LEFT|RIGHT`).\n";
  md += "- `experimenter/orders.csv`: `rater,position,stimulus`, every sequence.\n";
  md += "- `experimenter/kit.json`: all of the above for `voiceface review score`.\n\n";

  md += "## The order of presentation\n\n";
  md += "Each sequence is random (seeded) and balanced: its regular stimuli come in blocks of " + std::to_string(k) +
        ", each block holding every " + (o.design == Design::ab ? std::string("pair") : std::string("condition")) +
        " once, in the order of a Latin square (a Williams design's rows) shifted by one per rater, so that over "
        "every " + std::to_string(k) + " consecutive raters each " +
        (o.design == Design::ab ? std::string("pair") : std::string("condition")) +
        " stands exactly once at each position. Clips are placed at random within that pattern and never come "
        "twice in a row.";
  if (plan.rater_ids.size() % k != 0)
    md += " **With " + std::to_string(plan.rater_ids.size()) + " raters (not a multiple of " + std::to_string(k) +
          ") the positions are balanced only up to one sequence**: use " +
          std::to_string((plan.rater_ids.size() / k + 1) * k) + " for exact balance.";
  md += "\n\n";

  md += "## Running a session\n\n";
  md += "1. Give each participant one rater ID (`r01`, `r02`, ...), in order: the balance holds over consecutive IDs. "
        "ITU-R BT.500 asks for at least 15 valid raters; ITU-T P.913 for 24 in a controlled room.\n";
  md += "2. Copy `raters/` to the rating machine (never `experimenter/`), and open `raters/index.html` in Chromium "
        "or Firefox. Should a browser refuse to play local video, serve the folder instead:\n\n";
  md += "   ```sh\n   " + f.serve_hint + "\n   ```\n\n";
  md += "3. The rater enters the ID, watches each clip to the end (replays allowed; answers are enabled only after "
        "the first full play) and answers; the page keeps the answers after every clip, so a reload or a closed "
        "window continues where it stopped.\n";
  md += "4. At the end the page offers `ratings-rNN.csv` (`rater,stimulus,question,answer,response_ms`; the time "
        "from the end of the first play to the last click on that answer). Collect one file per rater.\n";
  md += "5. A sequence has " + minutes_text(clip_minutes * 1.0) + " of clips; with answering, a session takes about " +
        minutes_text(session) + ". ITU-R BT.500 advises sessions of at most 30 minutes; P.910 asks for a few "
        "training clips first (not rated, not part of this kit) so raters see the range of faces.\n\n";

  md += "## Scoring\n\n```sh\nvoiceface review score --kit KIT ratings/*.csv -o report --json report.json\n```\n\n";
  md += "Raters who fail a trap (" +
        (o.design == Design::ab ? std::string("prefer the side that shows the trap")
                                : std::string("answer `overall` more than 1 away from 1-2, i.e. 4 or 5")) +
        ") are excluded and listed. Per condition: MOS with its 95% confidence interval (Student t), n and standard "
        "deviation; pairs of conditions compared with a Wilcoxon signed-rank test over raters (Holm-corrected)" +
        (o.design == Design::ab ? std::string(", preference rates with a binomial test") : std::string()) +
        "; each rater's correlation with the rest of the panel; a bar chart and `report.md`.\n\n";

  md += "## Test report (ITU-T P.910, mandatory information)\n\n| item | this test |\n|---|---|\n";
  const auto row = [&](const std::string& item, const std::string& value) { md += "| " + item + " | " + value + " |\n"; };
  row("Purpose of the test", "**to fill in**");
  row("Test method", o.design == Design::acr ? "ACR" : o.design == Design::dcr ? "DCR, side by side with the reference" : "Pair comparison, side by side");
  row("Rating scale and wording", std::string(o.design == Design::ab ? "left / no preference / right" : "5-point, P.910 labels") +
                                      "; questions as listed above");
  row("Source material (SRC)", std::to_string(o.clips.size()) + " speech clips, " + seconds_text(*std::min_element(f.clip_seconds.begin(), f.clip_seconds.end())) +
                                   " to " + seconds_text(*std::max_element(f.clip_seconds.begin(), f.clip_seconds.end())) + " (listed above)");
  row("Conditions (HRC)", std::to_string(o.conditions.size()) + ", listed above, with " + std::to_string(o.traps.size()) + " traps");
  row("Stimulus format", f.settings["frame_size"].get<std::string>() + " at " + f.settings["fps"].get<std::string>() +
                             " fps, H.264 4:2:0 8-bit + AAC, MP4 (faststart)");
  row("Presentation", "one stimulus at a time in a browser page, replay allowed, no answer before one full play; order per rater as above");
  row("Number of raters and their IDs", std::to_string(plan.rater_ids.size()) + " sequences prepared; **to fill in: how many took part**");
  row("Rater screening", "traps (above) and agreement with the panel, by `review score`; **to fill in: vision and hearing checks, if any**");
  row("Raters' age, gender, expertise", "**to fill in**");
  row("Display (type, size, resolution), audio playback", "**to fill in**");
  row("Viewing distance and conditions (room lighting)", "**to fill in**");
  row("Session: training, duration, breaks", "about " + minutes_text(session) + " per sequence; **to fill in: training and breaks**");
  row("Date and place of the test", "**to fill in**");
  row("Results: MOS with 95% CI per condition, statistical tests", "`voiceface review score` (`report.md`)");
  return md;
}

}  // namespace voiceface::review
