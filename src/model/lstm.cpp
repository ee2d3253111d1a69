#include "model/lstm.h"

#include <stdexcept>
#include <string>

namespace voiceface::model {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// Steps in the order a direction reads them.
struct StepOrder {
  std::int64_t steps;
  bool reverse;
  std::int64_t operator[](std::int64_t k) const { return reverse ? steps - 1 - k : k; }
};

struct LstmLayerFunction : torch::autograd::Function<LstmLayerFunction> {
  // input [T, B, I]; returns h [T, B, H].
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& input, const torch::Tensor& w_ih,
                               const torch::Tensor& w_hh, const torch::Tensor& b_ih, const torch::Tensor& b_hh,
                               bool reverse) {
    const auto steps = input.size(0), batch = input.size(1), hidden = w_hh.size(1);
    const StepOrder order{steps, reverse};
    const torch::Tensor x = input.contiguous();
    // Every step's input contribution in one product; the recurrent one is added per step.
    // After the step, `gates` holds the activations i, f, g, o themselves, and tanh(c) is
    // kept: the backward pass needs nothing else.
    torch::Tensor gates = torch::addmm(b_ih + b_hh, x.view({steps * batch, -1}), w_ih.t()).view({steps, batch, 4 * hidden});
    torch::Tensor h = torch::empty({steps, batch, hidden}, x.options());
    torch::Tensor c = torch::empty({steps, batch, hidden}, x.options());
    torch::Tensor tanh_c = torch::empty({steps, batch, hidden}, x.options());
    const torch::Tensor w_hh_t = w_hh.t();
    for (std::int64_t k = 0; k < steps; ++k) {
      const auto t = order[k];
      torch::Tensor g = gates[t];  // [B, 4H]
      if (k > 0) g.addmm_(h[order[k - 1]], w_hh_t);
      auto chunks = g.chunk(4, 1);
      chunks[0].sigmoid_();
      chunks[1].sigmoid_();
      chunks[2].tanh_();
      chunks[3].sigmoid_();
      torch::Tensor c_t = c[t], tanh_c_t = tanh_c[t], h_t = h[t];
      torch::mul_out(c_t, chunks[0], chunks[2]);             // i * g
      if (k > 0) c_t.addcmul_(chunks[1], c[order[k - 1]]);  // + f * c_prev
      torch::tanh_out(tanh_c_t, c_t);
      torch::mul_out(h_t, chunks[3], tanh_c_t);              // o * tanh(c)
    }
    ctx->save_for_backward({x, w_ih, w_hh, gates, h, c, tanh_c});
    ctx->saved_data["reverse"] = reverse;
    return h;
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &x = saved[0], &w_ih = saved[1], &w_hh = saved[2], &gates = saved[3], &h = saved[4],
                        &c = saved[5], &tanh_c = saved[6];
    const bool reverse = ctx->saved_data["reverse"].toBool();
    const auto steps = x.size(0), batch = x.size(1), hidden = w_hh.size(1);
    const StepOrder order{steps, reverse};
    const torch::Tensor& grad_h_out = grad_outputs[0];

    // What the recursion multiplies by at each step depends on the forward pass only, so it
    // is formed for all steps at once, in a few large operations, before the walk back.
    // With dh and dc the gradients reaching step t's h and c (the carried ones included):
    //   dc += dh * o (1 - tanh(c)^2);   d(o) = dh * tanh(c) o (1 - o)
    //   d(i) = dc * g i (1 - i);  d(f) = dc * c_prev f (1 - f);  d(g) = dc * i (1 - g^2)
    //   then dc * f and d(gates) W_hh go to the step before.
    const auto a = gates.chunk(4, 2);  // i, f, g, o: [T, B, H] each
    const torch::Tensor &i = a[0], &f = a[1], &g = a[2], &o = a[3];
    const torch::Tensor to_c = o * (1 - tanh_c * tanh_c);
    const torch::Tensor to_o = tanh_c * o * (1 - o);
    torch::Tensor c_prev = torch::zeros_like(c);
    if (steps > 1) {
      if (reverse)
        c_prev.narrow(0, 0, steps - 1).copy_(c.narrow(0, 1, steps - 1));
      else
        c_prev.narrow(0, 1, steps - 1).copy_(c.narrow(0, 0, steps - 1));
    }
    const torch::Tensor to_ifg = torch::stack({g * i * (1 - i), c_prev * f * (1 - f), i * (1 - g * g)}, 2);  // [T, B, 3, H]

    // Gradients of the gates' pre-activations, per step: [T, B, 4H].
    torch::Tensor grad_gates = torch::empty_like(gates);
    torch::Tensor grad_h = torch::zeros({batch, hidden}, x.options());  // from the step after
    torch::Tensor grad_c = torch::zeros({batch, hidden}, x.options());
    for (std::int64_t k = steps - 1; k >= 0; --k) {
      const auto t = order[k];
      if (grad_h_out.defined()) grad_h += grad_h_out[t];
      grad_c.addcmul_(grad_h, to_c[t]);
      const torch::Tensor d = grad_gates[t];  // [B, 4H]
      torch::Tensor d_ifg = d.view({batch, 4, hidden}).narrow(1, 0, 3), d_o = d.narrow(1, 3 * hidden, hidden);
      torch::mul_out(d_ifg, grad_c.unsqueeze(1), to_ifg[t]);
      torch::mul_out(d_o, grad_h, to_o[t]);
      grad_c.mul_(f[t]);             // to the step before
      torch::mm_out(grad_h, d, w_hh);  // to the step before
    }

    // The weights' gradients, each one product over every step. The recurrent weight sees
    // h of the step before (none before the first step read).
    const torch::Tensor flat_grad = grad_gates.view({steps * batch, 4 * hidden});
    const torch::Tensor grad_w_ih = flat_grad.t().mm(x.view({steps * batch, -1}));
    torch::Tensor grad_w_hh;
    if (steps > 1) {
      // Steps read after the first, and the h each of them saw.
      const torch::Tensor later = reverse ? grad_gates.narrow(0, 0, steps - 1) : grad_gates.narrow(0, 1, steps - 1);
      const torch::Tensor before = reverse ? h.narrow(0, 1, steps - 1) : h.narrow(0, 0, steps - 1);
      grad_w_hh = later.reshape({-1, 4 * hidden}).t().mm(before.reshape({-1, hidden}));
    } else {
      grad_w_hh = torch::zeros_like(w_hh);
    }
    const torch::Tensor grad_bias = flat_grad.sum(0);
    const torch::Tensor grad_input = flat_grad.mm(w_ih).view(x.sizes());
    return {grad_input, grad_w_ih, grad_w_hh, grad_bias, grad_bias, torch::Tensor()};
  }
};

torch::Tensor parameter(const torch::OrderedDict<std::string, torch::Tensor>& params, const std::string& name) {
  const torch::Tensor* found = params.find(name);
  if (found == nullptr) throw std::logic_error("lstm_outputs: the LSTM has no parameter " + name);
  return *found;
}

}  // namespace

torch::Tensor lstm_layer(const torch::Tensor& input, const torch::Tensor& w_ih, const torch::Tensor& w_hh,
                         const torch::Tensor& b_ih, const torch::Tensor& b_hh, bool reverse) {
  return LstmLayerFunction::apply(input, w_ih, w_hh, b_ih, b_hh, reverse);
}

torch::Tensor lstm_outputs(torch::nn::LSTM& lstm, const torch::Tensor& input) {
  const auto& options = lstm->options;
  if (!options.batch_first() || !options.bias() || options.proj_size() != 0)
    throw std::logic_error("lstm_outputs: only batch-first LSTMs with biases and no projection");
  const auto params = lstm->named_parameters(false);  // built once, not per lookup
  torch::Tensor sequence = input.transpose(0, 1);     // [T, B, I]
  for (std::int64_t layer = 0; layer < options.num_layers(); ++layer) {
    if (layer > 0 && options.dropout() > 0 && lstm->is_training())
      sequence = torch::dropout(sequence, options.dropout(), /*train=*/true);
    std::vector<torch::Tensor> directions;
    for (const bool reverse : {false, true}) {
      if (reverse && !options.bidirectional()) break;
      const std::string suffix = "_l" + std::to_string(layer) + (reverse ? "_reverse" : "");
      directions.push_back(lstm_layer(sequence, parameter(params, "weight_ih" + suffix),
                                      parameter(params, "weight_hh" + suffix), parameter(params, "bias_ih" + suffix),
                                      parameter(params, "bias_hh" + suffix), reverse));
    }
    sequence = directions.size() == 1 ? directions[0] : torch::cat(directions, 2);
  }
  return sequence.transpose(0, 1);  // [B, T, H * directions]
}

}  // namespace voiceface::model
