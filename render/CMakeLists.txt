# The face renderer: AU track frame -> cartoon face image. Depends on the track type and
# OpenCV (core, imgproc) only; image files are the pipeline's business (OpenImageIO).
add_library(voiceface_render STATIC
  rig.cpp face_style.cpp draw_face.cpp face_renderer.cpp text.cpp contact_sheet.cpp compare_layout.cpp)
add_library(voiceface::render ALIAS voiceface_render)
# Headers are included as "render/xyz.h".
target_include_directories(voiceface_render PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(voiceface_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(voiceface_render PUBLIC voiceface::track opencv_core opencv_imgproc)
voiceface_warnings(voiceface_render)

# Style files (JSON), kept apart so the renderer itself needs no JSON library.
add_library(voiceface_style_file STATIC style_file.cpp)
target_link_libraries(voiceface_style_file PUBLIC voiceface_render PRIVATE nlohmann_json::nlohmann_json)
voiceface_warnings(voiceface_style_file)
