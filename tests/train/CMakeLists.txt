voiceface_test(train_tests metrics_test.cpp dataset_test.cpp loss_batch_test.cpp trainer_test.cpp evaluate_test.cpp
  LIBS voiceface::train)
