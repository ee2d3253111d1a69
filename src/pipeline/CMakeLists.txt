add_library(voiceface_pipeline STATIC expression.cpp image_io.cpp render_job.cpp track_source.cpp)
add_library(voiceface::pipeline ALIAS voiceface_pipeline)
target_link_libraries(voiceface_pipeline
  PUBLIC voiceface::common voiceface::audio voiceface::track voiceface::exports voiceface::render
  # Only track_source.cpp predicts; no header here includes the model (or libtorch).
  PRIVATE voiceface::model voiceface::mux PkgConfig::OIIO Threads::Threads)
voiceface_warnings(voiceface_pipeline)
