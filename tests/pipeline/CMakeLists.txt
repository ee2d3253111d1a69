# The pipeline's own pieces, below the command line: image files (OpenImageIO) against
# fixtures written by OpenCV's codecs, the output checks and the all-or-nothing writing of
# MP4 / PNG frames / contact sheet, and the CSV track source on real RAVDESS tracks.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

voiceface_test(pipeline_tests image_io_test.cpp render_job_test.cpp track_source_test.cpp alpha_outputs_test.cpp
  streamed_video_test.cpp
  LIBS voiceface::pipeline voiceface::model voiceface_mp4_probe opencv_imgcodecs PkgConfig::OIIO)
