# The exports read back by parsers written from each format's documentation (Rhubarb's
# README, Apple's blendshape list, Live2D's motion3.json schema).
voiceface_test(exports_tests exports_test.cpp LIBS voiceface::exports nlohmann_json::nlohmann_json)
