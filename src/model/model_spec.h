#pragma once
// What a model is, without the network itself: the architecture, the features it reads
// and the AUs it gives. Free of libtorch, so that options structs and tools that only name
// an architecture (the trainer's options, the command line) need not compile torch.
#include <string>
#include <vector>

#include "features/autocorrelation.h"

namespace voiceface::model {

enum class Architecture {
  cnn,        // Karras: formant convs + articulation convs along time + FC 256-150-AUs
  lstm,       // LSTM(K -> 256) over the window's frames, last step, FC 256-128-AUs
  cnn_lstm,   // the paper's proposal: formant convs, 1x1 convs to 1 channel, LSTM(1 -> 256),
              // last step, FC 256-128-AUs
  cnn_bilstm,  // ours: narrow formant convs, 1x1 to 32 channels, bidirectional LSTM(32 -> 2x128)
               // read at the window's centre, FC 256-128-AUs (see network.cpp for why)
  cnn_bilstm_seq  // ours: the same frame stage, then a temporal conv and a 2-layer BiLSTM over
                  // the WHOLE utterance with an output per audio frame (a sequence network)
};
// "cnn", "lstm", "cnn-lstm", "cnn-bilstm", "cnn-bilstm-seq".
std::string to_string(Architecture arch);
// Inverse of to_string; throws UsageError naming the accepted values.
Architecture parse_architecture(const std::string& name);
std::vector<Architecture> all_architectures();

struct ModelSpec {
  Architecture arch = Architecture::cnn_lstm;
  features::FeatureConfig features;
  std::vector<std::string> aus;  // output order, e.g. {"AU06", "AU12", "AU25", "AU26"}
};

}  // namespace voiceface::model
