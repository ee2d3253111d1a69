voiceface_test(train_tests augment_test.cpp metrics_test.cpp dataset_test.cpp loss_batch_test.cpp trainer_test.cpp evaluate_test.cpp
  plot_test.cpp LIBS voiceface::train)
# plot_test runs the experiment's plotting program from the build tree.
add_dependencies(train_tests voiceface_plot)
