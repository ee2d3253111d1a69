// Embeds the raters' page, src/review/page/review.html (src/review/CMakeLists.txt passes
// its absolute path and rebuilds this object when it changes).
#include "common/embed_file.h"

#ifndef VOICEFACE_REVIEW_PAGE_PATH
#error "VOICEFACE_REVIEW_PAGE_PATH must name the page to embed"
#endif

VOICEFACE_EMBED_FILE(voiceface_review_page, VOICEFACE_REVIEW_PAGE_PATH);
