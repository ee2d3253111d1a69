// Writes the model-file seed corpus: small random-weight models written by the product's
// own model_file API (make_model + save_model), so the seeds are exactly what voiceface
// writes. Usage: make_model_seeds OUT_DIR
// Every network has 256-wide recurrent or dense layers, so even one AU makes a model of
// 0.9 MB (cnn-bilstm) to 5.6 MB (cnn); the seeds are the two smallest, one recurrent-only
// (lstm) and one convolutional (cnn-bilstm): the parsing lives in the header, and every
// megabyte of payload only slows the fuzzer down.
#include <cstdio>
#include <exception>
#include <filesystem>

#include <torch/torch.h>

#include "model/model_file.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path out(argv[1]);
    std::filesystem::create_directories(out);
    torch::manual_seed(1);
    for (const auto arch : {voiceface::model::Architecture::lstm, voiceface::model::Architecture::cnn_bilstm}) {
      voiceface::model::ModelSpec spec;
      spec.arch = arch;
      spec.aus = {"AU12"};
      voiceface::model::Model model = voiceface::model::make_model(spec);
      model.info = {{"seed", "tests/fuzz/make_model_seeds"}};
      const auto path = out / (voiceface::model::to_string(arch) + ".vfm");
      voiceface::model::save_model(model, path);
      std::printf("%s\n", path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_model_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
