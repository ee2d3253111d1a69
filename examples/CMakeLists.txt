# Helper programs for examples/paper_experiment.sh.
# voiceface_plot: CSV columns -> PNG line plots, with OpenCV (imgcodecs for the PNG).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(voiceface_plot plot_curves.cpp)
target_link_libraries(voiceface_plot PRIVATE opencv_core opencv_imgproc opencv_imgcodecs CLI11::CLI11)
voiceface_warnings(voiceface_plot)
# Beside the voiceface executable: build/voiceface_plot.
set_target_properties(voiceface_plot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
