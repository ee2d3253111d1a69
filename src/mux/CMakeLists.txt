# The MP4 writer: BGR frames + an AudioClip -> H.264 + AAC in MP4 (libavformat/libavcodec).
# libav stays PRIVATE: callers see only voiceface types.
add_library(voiceface_mux STATIC mp4_writer.cpp)
add_library(voiceface::mux ALIAS voiceface_mux)
# voiceface::common brings the src/ include path, which also serves audio/audio_clip.h
# (header only), so the muxer does not depend on the audio decoders.
target_link_libraries(voiceface_mux PUBLIC voiceface::common PRIVATE PkgConfig::LIBAV)
voiceface_warnings(voiceface_mux)
