#include "model/lstm.h"

#include <cmath>
#include <cstring>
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

// The backward pass's view of one layer's saved buffers (all contiguous, float).
struct StepBuffers {
  const float* gates;        // [T, B, 4H]: the activations i, f, g, o
  const float* c;            // [T, B, H]
  const float* tanh_c;       // [T, B, H]
  const float* grad_output;  // [T, B, H], or null when no gradient reached the outputs
  float* grad_gates;         // [T, B, 4H]: written, the pre-activations' gradients
  std::int64_t batch, hidden;
};

// Step t's gate gradients, from grad_h (what the step after sent back; the output's own
// gradient is added here) and grad_c (likewise; left holding what goes to the step before,
// dc * f). `previous` is the step read before t, or -1 for the first (its c is zero).
void step_gate_gradients(const StepBuffers& s, std::int64_t t, std::int64_t previous, float* grad_h, float* grad_c) {
  const std::int64_t hidden = s.hidden, cells = s.batch * hidden;
  for (std::int64_t b = 0; b < s.batch; ++b) {
    const float* gate = s.gates + (t * s.batch + b) * 4 * hidden;
    const float *in = gate, *forget = gate + hidden, *cand = gate + 2 * hidden, *out = gate + 3 * hidden;
    const float* tanh_c = s.tanh_c + t * cells + b * hidden;
    const float* c_prev = previous >= 0 ? s.c + previous * cells + b * hidden : nullptr;
    const float* from_output = s.grad_output != nullptr ? s.grad_output + t * cells + b * hidden : nullptr;
    float* d = s.grad_gates + (t * s.batch + b) * 4 * hidden;
    float *dh = grad_h + b * hidden, *dc = grad_c + b * hidden;
    for (std::int64_t j = 0; j < hidden; ++j) {
      const float h_grad = dh[j] + (from_output != nullptr ? from_output[j] : 0.0f);
      const float i = in[j], f = forget[j], g = cand[j], o = out[j], tc = tanh_c[j];
      const float c_grad = dc[j] + h_grad * o * (1 - tc * tc);
      d[j] = c_grad * g * i * (1 - i);
      d[hidden + j] = c_prev != nullptr ? c_grad * c_prev[j] * f * (1 - f) : 0.0f;
      d[2 * hidden + j] = c_grad * i * (1 - g * g);
      d[3 * hidden + j] = h_grad * tc * o * (1 - o);
      dc[j] = c_grad * f;
    }
  }
}

// out[b, :] += a[b, :] W for a batch of a few rows: a [B, K], W [K, N] row-major, out
// [B, N]; the LSTM's recurrent product per step (gates += h_prev W_hh^T forward, dh =
// d(gates) W_hh backward). OpenBLAS packs both operands of every product: for the sequence
// network's four chunks a step, packing the weight cost as much as the product itself (18%
// and 25% of predict's time). Here 16 outputs of up to four rows stay in registers while
// the loop walks down W (one cache line of it per k), so the weight is read once per four
// rows and never copied. Built for AVX2 with FMA as well as the baseline x86-64, the CPU
// choosing at load time (only the AVX2 build has been measured: docs/performance.md).
using Floats8 = float __attribute__((vector_size(32), aligned(4), may_alias));

__attribute__((target_clones("arch=x86-64-v3", "default"))) void add_product_small_batch(
    float* out, const float* a, const float* w, std::int64_t batch, std::int64_t k_size, std::int64_t n_size) {
  constexpr std::int64_t kRows = 4, kCols = 16;
  std::int64_t b0 = 0;
  for (; b0 + kRows <= batch && n_size % kCols == 0; b0 += kRows) {
    for (std::int64_t j = 0; j < n_size; j += kCols) {
      Floats8 acc[kRows][2];
      for (std::int64_t r = 0; r < kRows; ++r) {
        acc[r][0] = *reinterpret_cast<const Floats8*>(out + (b0 + r) * n_size + j);
        acc[r][1] = *reinterpret_cast<const Floats8*>(out + (b0 + r) * n_size + j + 8);
      }
      for (std::int64_t k = 0; k < k_size; ++k) {
        const Floats8 w0 = *reinterpret_cast<const Floats8*>(w + k * n_size + j);
        const Floats8 w1 = *reinterpret_cast<const Floats8*>(w + k * n_size + j + 8);
        for (std::int64_t r = 0; r < kRows; ++r) {
          const float factor = a[(b0 + r) * k_size + k];
          acc[r][0] += factor * w0;
          acc[r][1] += factor * w1;
        }
      }
      for (std::int64_t r = 0; r < kRows; ++r) {
        *reinterpret_cast<Floats8*>(out + (b0 + r) * n_size + j) = acc[r][0];
        *reinterpret_cast<Floats8*>(out + (b0 + r) * n_size + j + 8) = acc[r][1];
      }
    }
  }
  for (; b0 < batch; ++b0) {  // the rows left over, one at a time
    float* row = out + b0 * n_size;
    for (std::int64_t k = 0; k < k_size; ++k) {
      const float factor = a[b0 * k_size + k];
      const float* w_row = w + k * n_size;
      for (std::int64_t j = 0; j < n_size; ++j) row[j] += factor * w_row[j];
    }
  }
}

// ---- a step's activations, eight cells at a time ---------------------------------------
// libtorch's sigmoid and tanh are fast on large tensors, but a step is 8 operators on a few
// thousand values (for predict's four chunks, 512 a gate), where dispatching each cost more
// than its arithmetic. One pass per step computes the gates' activations, c, tanh(c) and h.
using Vec8 = float __attribute__((vector_size(32)));
using Int8 = std::int32_t __attribute__((vector_size(32)));

// The helpers work in place on references: a vector passed or returned by value would cross
// the calling convention that differs between AVX and non-AVX code (GCC warns of it, clang
// refuses it), and they are inlined into each of activate_step's clones anyway.
#define VOICEFACE_VECTOR_INLINE inline __attribute__((always_inline))

// x = e^x to about 2 ulp (Cephes's expf): 2^n by the exponent bits, n = round(x log2 e),
// times a polynomial on the remainder. x is clamped to [-87, 88], where 2^n stays normal.
VOICEFACE_VECTOR_INLINE void exp8(Vec8& x) {
  x = x > 88.0f ? Vec8{} + 88.0f : x;
  x = x < -87.0f ? Vec8{} - 87.0f : x;
  const float round_magic = 12582912.0f;  // 1.5 * 2^23: adding and taking it away rounds
  const Vec8 n = (x * 1.44269504088896341f + round_magic) - round_magic;
  const Vec8 r = x - n * 0.693359375f - n * -2.12194440e-4f;  // ln 2 in two parts
  Vec8 p = r * 1.9875691500e-4f + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const Int8 bits = (__builtin_convertvector(n, Int8) + 127) << 23;
  Vec8 scale;
  std::memcpy(&scale, &bits, sizeof scale);
  x = (p * r * r + r + 1.0f) * scale;
}

// x = 1 / (1 + e^-x)
VOICEFACE_VECTOR_INLINE void sigmoid8(Vec8& x) {
  x = -x;
  exp8(x);
  x = 1.0f / (1.0f + x);
}

// x = tanh x: Cephes's odd polynomial below |x| = 0.625 (where 1 - 2 / (e^2|x| + 1) would
// cancel), that formula above.
VOICEFACE_VECTOR_INLINE void tanh8(Vec8& x) {
  const Vec8 ax = x < 0.0f ? -x : x;
  Vec8 e = 2.0f * ax;
  exp8(e);
  Vec8 far = 1.0f - 2.0f / (e + 1.0f);
  far = x < 0.0f ? -far : far;
  const Vec8 z = x * x;
  Vec8 p = z * -5.70498872745e-3f + 2.06390887954e-2f;
  p = p * z - 5.37397155531e-2f;
  p = p * z + 1.33314422036e-1f;
  p = p * z - 3.33332819422e-1f;
  const Vec8 near = p * z * x + x;
  x = ax < 0.625f ? near : far;
}

float sigmoid1(float x) { return 1.0f / (1.0f + std::exp(-x)); }

// One step of every row: `gates` [B, 4H] holds the pre-activations and is left holding the
// activations i, f, g, o (what the backward pass reads); c_prev is null at the first step.
__attribute__((target_clones("arch=x86-64-v3", "default"))) void activate_step(
    float* gates, const float* c_prev, float* c, float* tanh_c, float* h, std::int64_t batch, std::int64_t hidden) {
  for (std::int64_t b = 0; b < batch; ++b) {
    float *in = gates + b * 4 * hidden, *forget = in + hidden, *cand = in + 2 * hidden, *out = in + 3 * hidden;
    const float* cp = c_prev != nullptr ? c_prev + b * hidden : nullptr;
    float *cr = c + b * hidden, *tr = tanh_c + b * hidden, *hr = h + b * hidden;
    std::int64_t j = 0;
    for (; j + 8 <= hidden; j += 8) {
      Vec8 i = *reinterpret_cast<const Floats8*>(in + j), f = *reinterpret_cast<const Floats8*>(forget + j),
           g = *reinterpret_cast<const Floats8*>(cand + j), o = *reinterpret_cast<const Floats8*>(out + j);
      sigmoid8(i);
      sigmoid8(f);
      tanh8(g);
      sigmoid8(o);
      Vec8 cell = i * g;
      if (cp != nullptr) cell += f * *reinterpret_cast<const Floats8*>(cp + j);
      Vec8 tc = cell;
      tanh8(tc);
      *reinterpret_cast<Floats8*>(in + j) = i;
      *reinterpret_cast<Floats8*>(forget + j) = f;
      *reinterpret_cast<Floats8*>(cand + j) = g;
      *reinterpret_cast<Floats8*>(out + j) = o;
      *reinterpret_cast<Floats8*>(cr + j) = cell;
      *reinterpret_cast<Floats8*>(tr + j) = tc;
      *reinterpret_cast<Floats8*>(hr + j) = o * tc;
    }
    for (; j < hidden; ++j) {  // a width that is not a multiple of 8
      in[j] = sigmoid1(in[j]);
      forget[j] = sigmoid1(forget[j]);
      cand[j] = std::tanh(cand[j]);
      out[j] = sigmoid1(out[j]);
      cr[j] = cp != nullptr ? in[j] * cand[j] + forget[j] * cp[j] : in[j] * cand[j];
      tr[j] = std::tanh(cr[j]);
      hr[j] = out[j] * tr[j];
    }
  }
}

#undef VOICEFACE_VECTOR_INLINE

// At most this many rows a step take add_product_small_batch; more take the BLAS, whose
// packing pays off (the window networks' 64 windows a minibatch).
constexpr std::int64_t kSmallBatch = 8;

struct LstmLayerFunction : torch::autograd::Function<LstmLayerFunction> {
  // input [T, B, I]; returns h [T, B, H].
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& input, const torch::Tensor& w_ih,
                               const torch::Tensor& w_hh, const torch::Tensor& b_ih, const torch::Tensor& b_hh,
                               bool reverse) {
    const auto steps = input.size(0), batch = input.size(1), hidden = w_hh.size(1);
    const StepOrder order{steps, reverse};
    const torch::Tensor x = input.contiguous();
    if (x.scalar_type() != torch::kFloat) throw std::logic_error("lstm_layer: only float32 is written out");
    // Every step's input contribution in one product; the recurrent one is added per step.
    // After the step, `gates` holds the activations i, f, g, o themselves, and tanh(c) is
    // kept: the backward pass needs nothing else.
    torch::Tensor gates = torch::addmm(b_ih + b_hh, x.view({steps * batch, -1}), w_ih.t()).view({steps, batch, 4 * hidden});
    torch::Tensor h = torch::empty({steps, batch, hidden}, x.options());
    torch::Tensor c = torch::empty({steps, batch, hidden}, x.options());
    torch::Tensor tanh_c = torch::empty({steps, batch, hidden}, x.options());
    const bool small_batch = batch <= kSmallBatch;
    const torch::Tensor w_hh_t = small_batch ? w_hh.t().contiguous() : w_hh.t();
    float *gates_p = gates.data_ptr<float>(), *h_p = h.data_ptr<float>(), *c_p = c.data_ptr<float>(),
          *tanh_c_p = tanh_c.data_ptr<float>();
    const std::int64_t cells = batch * hidden;  // a step's h or c; its gates are 4x that
    for (std::int64_t k = 0; k < steps; ++k) {
      const auto t = order[k], before = k > 0 ? order[k - 1] : -1;
      float* step_gates = gates_p + t * 4 * cells;
      if (before >= 0 && small_batch) {
        add_product_small_batch(step_gates, h_p + before * cells, w_hh_t.data_ptr<float>(), batch, hidden, 4 * hidden);
      } else if (before >= 0) {
        torch::Tensor view = gates[t];
        view.addmm_(h[before], w_hh_t);
      }
      activate_step(step_gates, before >= 0 ? c_p + before * cells : nullptr, c_p + t * cells, tanh_c_p + t * cells,
                    h_p + t * cells, batch, hidden);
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

    // Per step, with dh and dc the gradients reaching step t's h and c (the carried ones
    // included):
    //   dc += dh * o (1 - tanh(c)^2);   d(o) = dh * tanh(c) o (1 - o)
    //   d(i) = dc * g i (1 - i);  d(f) = dc * c_prev f (1 - f);  d(g) = dc * i (1 - g^2)
    //   then dc * f and d(gates) W_hh go to the step before.
    // The elementwise part is one loop over the step's B x H cells (step_gate_gradients),
    // where tensor operations made a dozen passes over [T, B, H] buffers. (The forward pass
    // took only float32, so the saved buffers are float.)
    const torch::Tensor grad_from_outputs = grad_h_out.defined() ? grad_h_out.contiguous() : torch::Tensor();
    torch::Tensor grad_gates = torch::empty_like(gates);  // of the pre-activations: [T, B, 4H]
    torch::Tensor grad_h = torch::zeros({batch, hidden}, x.options());  // from the step after
    torch::Tensor grad_c = torch::zeros({batch, hidden}, x.options());
    const bool small_batch = batch <= kSmallBatch;
    const torch::Tensor w_hh_contiguous = small_batch ? w_hh.contiguous() : w_hh;
    const StepBuffers buffers{gates.data_ptr<float>(), c.data_ptr<float>(), tanh_c.data_ptr<float>(),
                              grad_from_outputs.defined() ? grad_from_outputs.data_ptr<float>() : nullptr,
                              grad_gates.data_ptr<float>(), batch, hidden};
    for (std::int64_t k = steps - 1; k >= 0; --k) {
      const auto t = order[k];
      step_gate_gradients(buffers, t, k > 0 ? order[k - 1] : -1, grad_h.data_ptr<float>(), grad_c.data_ptr<float>());
      if (k == 0) break;
      if (small_batch) {  // to the step before
        grad_h.zero_();
        add_product_small_batch(grad_h.data_ptr<float>(), buffers.grad_gates + t * batch * 4 * hidden,
                                w_hh_contiguous.data_ptr<float>(), batch, 4 * hidden, hidden);
      } else {
        torch::mm_out(grad_h, grad_gates[t], w_hh);
      }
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
    // The first layer's input (features) needs none.
    const torch::Tensor grad_input = ctx->needs_input_grad(0) ? flat_grad.mm(w_ih).view(x.sizes()) : torch::Tensor();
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
