# The job API: one function per command (render, compare, predict, make, check, rig-sheet, batch)
# that owns its output checks, the order of the work and its progress events. The CLI is
# a client of it; so is anything else that wants what a command does.
add_library(voiceface_jobs STATIC look.cpp jobs.cpp batch.cpp run_record.cpp)
add_library(voiceface::jobs ALIAS voiceface_jobs)
target_link_libraries(voiceface_jobs
  PUBLIC voiceface::pipeline voiceface::check
  PRIVATE voiceface_style_file nlohmann_json::nlohmann_json)
target_compile_definitions(voiceface_jobs PRIVATE VOICEFACE_VERSION="${PROJECT_VERSION}")  # for run records
voiceface_warnings(voiceface_jobs)
