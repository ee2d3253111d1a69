# Training and evaluation (libtorch): data sets paired by RAVDESS name or manifest, Karras's
# position + motion loss, the trainer, the per-epoch validation, evaluation metrics and
# baselines.
add_library(voiceface_train STATIC
  augment.cpp batch.cpp dataset.cpp evaluate.cpp losses.cpp metrics.cpp trainer.cpp validation.cpp)
add_library(voiceface::train ALIAS voiceface_train)
target_link_libraries(voiceface_train PUBLIC voiceface_model voiceface_audio voiceface::track voiceface_features voiceface::degrade
  ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
voiceface_warnings(voiceface_train)
