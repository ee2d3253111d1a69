#pragma once
// An LSTM's forward and backward passes written out, for the parameters of a
// torch::nn::LSTM.
//
// Why: libtorch 1.13's LSTM on a CPU runs each time step as a dozen small operators, each
// recorded for autograd, and its backward pass as as many again, with the recurrent
// weight's gradient summed from one small matrix product per step; for the paper's
// CNN-LSTM (256 units, 65 or 130 steps, 64 windows a minibatch) that overhead was half of
// the LSTM's time (docs/performance.md, "Training"). Here the whole sequence is one autograd
// node: the forward pass keeps each step's gate activations and cell state in one buffer,
// and the backward pass walks the steps back with one matrix product each for the hidden
// state's gradient, then forms the weights' gradients as ONE product over all steps. The
// arithmetic is the same as torch's (gate order i, f, g, o; both biases), so a model trains
// and predicts as with nn::LSTM, up to float rounding.
#include <torch/torch.h>

namespace voiceface::model {

// The output sequence of `lstm` (any number of layers, one or two directions) for a
// batch-first input [B, T, I] from zero initial states: [B, T, H * directions], as
// std::get<0>(lstm->forward(input)). Dropout between layers (the module's option) is
// applied in training mode, as nn::LSTM applies it.
torch::Tensor lstm_outputs(torch::nn::LSTM& lstm, const torch::Tensor& input);

// One layer in one direction: input [T, B, I] time-major -> [T, B, H]; `reverse` reads the
// steps from last to first. The weights as nn::LSTM holds them: w_ih [4H, I], w_hh [4H, H],
// b_ih and b_hh [4H].
torch::Tensor lstm_layer(const torch::Tensor& input, const torch::Tensor& w_ih, const torch::Tensor& w_hh,
                         const torch::Tensor& b_ih, const torch::Tensor& b_hh, bool reverse);

}  // namespace voiceface::model
