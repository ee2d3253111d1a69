# Impression tests (ITU-T P.910): `review build` renders blinded stimuli in balanced
# random orders with the raters' page; `review score` screens and analyses the ratings.
# A client of the pipeline like the jobs, with the raters' page built into the library.
add_library(voiceface_review STATIC
  design.cpp sources.cpp pair_renderer.cpp staged_directory.cpp page.cpp page_data.cpp kit_readme.cpp kit.cpp
  stats.cpp score.cpp)
add_library(voiceface::review ALIAS voiceface_review)
target_link_libraries(voiceface_review
  PUBLIC voiceface::jobs nlohmann_json::nlohmann_json
  PRIVATE voiceface_features)
set(VOICEFACE_REVIEW_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/page/review.html)
set_source_files_properties(page_data.cpp PROPERTIES
  COMPILE_DEFINITIONS "VOICEFACE_REVIEW_PAGE_PATH=\"${VOICEFACE_REVIEW_PAGE}\""
  OBJECT_DEPENDS ${VOICEFACE_REVIEW_PAGE})
voiceface_warnings(voiceface_review)
