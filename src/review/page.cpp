#include "review/page.h"

#include <stdexcept>

// src/review/page/review.html, embedded by page_data.cpp.
extern "C" const char voiceface_review_page_begin[];
extern "C" const char voiceface_review_page_end[];

namespace voiceface::review {

std::string rater_page(const PageContent& content) {
  nlohmann::json data;
  data["kit"] = content.kit_id;
  data["design"] = to_string(content.design);
  data["questions"] = nlohmann::json::array();
  for (const Question& q : content.questions) data["questions"].push_back({{"id", q.id}, {"text", q.text}});
  data["scale"] = nlohmann::json::array();
  for (const ScalePoint& p : answer_scale(content.design)) data["scale"].push_back({{"value", p.value}, {"label", p.label}});
  data["raters"] = content.orders;
  data["width"] = content.frame.width;
  data["height"] = content.frame.height;
  // Inside <script>: no "</script>" may appear, so every '<' is written as \u003c.
  std::string json;
  for (const char c : data.dump()) json += c == '<' ? std::string("\\u003c") : std::string(1, c);

  std::string page(voiceface_review_page_begin, voiceface_review_page_end);
  const std::string placeholder = "@KIT_DATA@";
  const auto at = page.find(placeholder);
  if (at == std::string::npos) throw std::logic_error("the review page template has no " + placeholder);
  page.replace(at, placeholder.size(), json);
  return page;
}

}  // namespace voiceface::review
