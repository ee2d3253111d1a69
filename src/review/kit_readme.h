#pragma once
// KIT/experimenter/README.md: what was built, the design, the counts, how to run a
// session and score it, and ITU-T P.910's test-report items with what the kit knows.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "review/design.h"

namespace voiceface::review {

struct ReadmeFacts {
  const Plan& plan;
  const std::vector<Question>& questions;
  const std::vector<double>& clip_seconds;  // per clip
  const nlohmann::json& settings;           // kit.json's "settings"
  const std::string& serve_hint;
};

std::string kit_readme(const ReadmeFacts& facts);

// What a source spec shows, in words ("the clip's own OpenFace track", ...).
std::string describe_source(const SourceSpec& source);

}  // namespace voiceface::review
