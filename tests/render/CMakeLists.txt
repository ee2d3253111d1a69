voiceface_test(render_rig_test rig_test.cpp LIBS voiceface::render)
voiceface_test(render_draw_test draw_test.cpp transparent_test.cpp LIBS voiceface::render)
voiceface_test(render_style_file_test style_file_test.cpp LIBS voiceface_style_file)
voiceface_test(render_layout_test compare_layout_test.cpp contact_sheet_test.cpp LIBS voiceface::render)
