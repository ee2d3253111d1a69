#pragma once
// The raters' page: one self-contained HTML file (inline CSS and hand-written JS, no
// network), with the kit embedded as JSON, since fetch() of a local file fails under
// file:// in Chromium. The page itself is src/review/page/review.html, built into the
// program; the kit fills its one placeholder.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "review/design.h"

namespace voiceface::review {

struct PageContent {
  std::string kit_id;         // keys the page's localStorage
  Design design = Design::acr;
  std::vector<Question> questions;
  nlohmann::json orders;      // {"r01": ["s004", ...], ...}
  cv::Size frame;             // the stimuli's frame size
};

// The page's text. Nothing in it but stimulus ids, rater ids, the questions and the scale.
std::string rater_page(const PageContent& content);

}  // namespace voiceface::review
