// `voiceface review build` and `voiceface review score`: thin wrappers over src/review.
#include <string>
#include <vector>

#include "cli/commands.h"
#include "review/kit.h"
#include "review/score.h"

namespace voiceface::cli {
namespace {

struct ScoreArgs {
  std::string kit, out_dir, json;
  std::vector<std::string> ratings;
  bool overwrite = false;
};

}  // namespace

void register_review_commands(CLI::App& app, std::vector<Command>& commands) {
  auto* review = app.add_subcommand("review", "impression tests (ITU-T P.910): blinded stimuli, the raters' page, scoring");
  review->require_subcommand(1);
  {
    auto args = std::make_shared<review::BuildOptions>();
    auto* cmd = review->add_subcommand("build", "render a blinded, balanced impression-test kit with its raters' page");
    cmd->add_option("--out", args->out, "the kit folder to write (raters/ and experimenter/)")->required();
    cmd->add_option("--clips", args->clips, "clip list CSV: columns audio (required) and track, relative to the list")
        ->required();
    cmd->add_option("--condition", args->conditions,
                    "NAME=SPEC, repeat: SPEC truth (the clip's track), model:FILE, model: (the built-in model), "
                    "tracks:DIR (DIR/CLIP.csv), loudness, still")
        ->type_name("NAME=SPEC")
        ->required();
    cmd->add_option("--design", args->design, "acr (one face), dcr (beside the reference), ab (two conditions)")
        ->check(CLI::IsMember({"acr", "dcr", "ab"}))
        ->capture_default_str();
    cmd->add_option("--raters", args->raters, "rater sequences to prepare")->check(CLI::Range(1, 999))->capture_default_str();
    cmd->add_option("--seed", args->seed, "seed of the orders, the stimulus names, the trap clips and the blinks")
        ->capture_default_str();
    cmd->add_option("--trap", args->traps,
                    "NAME=SPEC with a known answer, repeat: offset:+300 (the built-in model, audio 300 ms late), "
                    "offset:MS:SPEC, still, ...")
        ->type_name("NAME=SPEC");
    cmd->add_option("--question", args->questions,
                    "ID=TEXT, a question asked after 'overall' (repeat); overall=TEXT rewords the first")
        ->type_name("ID=TEXT");
    add_look_options(cmd, args->look, "512x512", "one face's size WIDTHxHEIGHT (dcr and ab put two side by side)", false);
    add_encode_options(cmd, args->encode);
    commands.push_back({cmd,
                        [args](const GlobalArgs& global, Reporter& reporter) {
                          args->threads = global.threads;
                          const review::BuildSummary summary = review::run_review_build(*args, reporter.progress());
                          reporter.progress().note(std::to_string(summary.stimuli) + " stimuli, " +
                                                   std::to_string(summary.raters) + " rater sequences of " +
                                                   std::to_string(summary.per_rater) + "; raters get " +
                                                   (summary.kit / "raters").string() + "/ only (open index.html)");
                          reporter.progress().note("if a browser will not play local video: " + summary.serve_hint);
                          return CommandResult{summary.kit.string()};
                        },
                        [args] { return args->clips.string(); }});
  }
  {
    auto args = std::make_shared<ScoreArgs>();
    auto* cmd = review->add_subcommand("score", "screen and analyse the ratings of a kit: MOS, CIs, pairwise tests, report");
    cmd->add_option("--kit", args->kit, "the kit folder review build wrote")->required();
    cmd->add_option("ratings", args->ratings, "the raters' CSVs (rater,stimulus,question,answer,response_ms)")->required();
    cmd->add_option("-o,--output", args->out_dir, "the report folder to write (report.md, charts, report.json)")->required();
    cmd->add_option("--json", args->json, "also write the scores as JSON here");
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace the report folder and JSON if they exist");
    commands.push_back({cmd,
                        [args](const GlobalArgs&, Reporter& reporter) {
                          review::ScoreOptions options;
                          options.kit = args->kit;
                          options.ratings.assign(args->ratings.begin(), args->ratings.end());
                          options.out_dir = args->out_dir;
                          options.json = args->json;
                          options.overwrite = args->overwrite;
                          return CommandResult{review::run_review_score(options, reporter.progress())};
                        },
                        [args] { return args->kit; }});
  }
}

}  // namespace voiceface::cli
