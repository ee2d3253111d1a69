# Impression tests: the design's balance, the statistics, scoring, the loudness
# condition, `voiceface review build/score` end to end (blinding checked with ffprobe),
# and the raters' page in Debian's headless Chromium.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
voiceface_test(review_tests design_test.cpp stats_test.cpp score_test.cpp loudness_test.cpp review_cli_test.cpp
  LIBS voiceface::review voiceface::train voiceface_mp4_probe nlohmann_json::nlohmann_json)
# The end-to-end cases run build/voiceface.
add_dependencies(review_tests voiceface)

# The raters' page in a real browser: Debian's chromium driven by playwright-core, which
# the test installs with `npm ci` from package-lock.json into the build tree (no browser
# download). It fails, naming what is missing, without node, npm or chromium.
set(VOICEFACE_PAGE_DEPS ${CMAKE_CURRENT_BINARY_DIR}/page-deps)
configure_file(package.json ${VOICEFACE_PAGE_DEPS}/package.json COPYONLY)
configure_file(package-lock.json ${VOICEFACE_PAGE_DEPS}/package-lock.json COPYONLY)
add_test(NAME Review.PageInChromium
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_page_test.sh $<TARGET_FILE:voiceface> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/page-test ${VOICEFACE_PAGE_DEPS})
set_tests_properties(Review.PageInChromium PROPERTIES TIMEOUT 300)
