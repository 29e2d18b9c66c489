#include "model/wm_nn.h"

#ifdef LIDARAD_HAVE_DNNL
#include <oneapi/dnnl/dnnl.h>
#endif

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lidarad::model::wm {

void trunc_normal_(torch::Tensor w, int64_t fan_in, double outscale) {
  torch::NoGradGuard no_grad;
  const double std = 1.1368 * std::sqrt(1.0 / static_cast<double>(std::max<int64_t>(1, fan_in))) * outscale;
  // inverse-CDF sampling of a standard normal truncated to [-2, 2]
  const double lo = 0.5 * (1.0 + std::erf(-2.0 / std::sqrt(2.0)));
  const double hi = 0.5 * (1.0 + std::erf(2.0 / std::sqrt(2.0)));
  auto u = torch::empty_like(w).uniform_(lo, hi);
  w.copy_(torch::erfinv(2.0 * u - 1.0).mul_(std::sqrt(2.0) * std).clamp_(-2.0 * std, 2.0 * std));
}

void init_linear_(const torch::nn::Linear& layer, double outscale) {
  trunc_normal_(layer->weight, layer->weight.size(1), outscale);
  if (layer->bias.defined()) {
    torch::NoGradGuard no_grad;
    layer->bias.zero_();
  }
}

namespace {

// Fused RMSNorm for contiguous float32 CPU tensors, as one autograd node with a hand-written
// backward. Why our own kernel: LibTorch 1.13 has no rms_norm, and the composite
// x * rsqrt(mean(x^2) + eps) * scale costs six element-wise passes forward and about ten in the
// backward over activations of up to [16 384, 256] per layer in imagination; those passes, not the
// matrix products, were the largest share of a world-model update (bench_model_wm_update --profile).
// This kernel reads x twice forward and twice backward. Rows are split into fixed chunks of
// kRowsPerChunk, so the scale gradient is summed in the same order whatever the thread count.
constexpr int64_t kRowsPerChunk = 128;

struct RmsNormFunction : public torch::autograd::Function<RmsNormFunction> {
  // x [N, d] contiguous float32 CPU, scale [d]: returns x / sqrt(mean(x^2) + eps) * scale
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const torch::Tensor& scale, double eps) {
    const int64_t n = x.size(0), d = x.size(1);
    auto out = torch::empty_like(x);
    auto rinv = torch::empty({n}, x.options());
    const auto scale_c = scale.contiguous();
    const float* px = x.data_ptr<float>();
    const float* ps = scale_c.data_ptr<float>();
    float* po = out.data_ptr<float>();
    float* pr = rinv.data_ptr<float>();
    const float inv_d = 1.0f / static_cast<float>(d);
    const auto feps = static_cast<float>(eps);
    at::parallel_for(0, n, std::max<int64_t>(1, 16384 / std::max<int64_t>(1, d)), [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        const float* xi = px + i * d;
        float acc = 0.0f;
#pragma omp simd reduction(+ : acc)
        for (int64_t j = 0; j < d; ++j) acc += xi[j] * xi[j];
        const float r = 1.0f / std::sqrt(acc * inv_d + feps);
        pr[i] = r;
        float* oi = po + i * d;
#pragma omp simd
        for (int64_t j = 0; j < d; ++j) oi[j] = xi[j] * r * ps[j];
      }
    });
    ctx->save_for_backward({x, scale_c, rinv});
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& x = saved[0];
    const auto& scale = saved[1];
    const auto& rinv = saved[2];
    const auto g = grads[0].contiguous();
    const int64_t n = x.size(0), d = x.size(1);
    const int64_t chunks = (n + kRowsPerChunk - 1) / kRowsPerChunk;
    auto dx = torch::empty_like(x);
    auto partial = torch::zeros({chunks, d}, x.options());
    const float* px = x.data_ptr<float>();
    const float* ps = scale.data_ptr<float>();
    const float* pr = rinv.data_ptr<float>();
    const float* pg = g.data_ptr<float>();
    float* pdx = dx.data_ptr<float>();
    float* pp = partial.data_ptr<float>();
    const float inv_d = 1.0f / static_cast<float>(d);
    at::parallel_for(0, chunks, 1, [&](int64_t begin, int64_t end) {
      for (int64_t c = begin; c < end; ++c) {
        float* pc = pp + c * d;
        const int64_t row_end = std::min(n, (c + 1) * kRowsPerChunk);
        for (int64_t i = c * kRowsPerChunk; i < row_end; ++i) {
          const float* xi = px + i * d;
          const float* gi = pg + i * d;
          const float r = pr[i];
          // with nrm = x * r and gn = g * scale: dx = r * (gn - nrm * mean(gn * nrm))
          float dot = 0.0f;
#pragma omp simd reduction(+ : dot)
          for (int64_t j = 0; j < d; ++j) dot += gi[j] * ps[j] * xi[j];
          const float k = dot * r * r * inv_d;
          float* dxi = pdx + i * d;
#pragma omp simd
          for (int64_t j = 0; j < d; ++j) {
            dxi[j] = r * (gi[j] * ps[j] - xi[j] * k);
            pc[j] += gi[j] * xi[j] * r;
          }
        }
      }
    });
    return {dx, partial.sum(0), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor rms_norm(const torch::Tensor& x, const torch::Tensor& scale, double eps) {
  const int64_t d = x.size(-1);
  if (x.device().is_cpu() && x.scalar_type() == torch::kFloat32 && scale.scalar_type() == torch::kFloat32 &&
      x.numel() > 0) {
    const auto flat = x.reshape({-1, d}).contiguous();
    return RmsNormFunction::apply(flat, scale, eps).reshape(x.sizes());
  }
  return rms_norm_reference(x, scale, eps);
}

torch::Tensor rms_norm_reference(const torch::Tensor& x, const torch::Tensor& scale, double eps) {
  return x * torch::rsqrt(x.pow(2).mean(-1, true) + eps) * scale;
}

#ifdef LIDARAD_HAVE_DNNL
namespace {

// Linear layers through oneDNN's sgemm. Why: LibTorch sends float matrix products to OpenBLAS,
// whose own thread pool competes with LibTorch's OpenMP pool for the two cores (the element-wise
// work between the products runs on OpenMP); the usual fix, OPENBLAS_NUM_THREADS=1, leaves every
// product on one core. oneDNN runs its GEMM on the same OpenMP pool as LibTorch, so both cores
// serve the products and nothing spins (docs/world-model.md, "Threads and speed").
void sgemm(char ta, char tb, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b,
           int64_t ldb, float beta, float* c, int64_t ldc) {
  const auto status = dnnl_sgemm(ta, tb, m, n, k, 1.0f, a, lda, b, ldb, beta, c, ldc);
  if (status != dnnl_success) throw std::runtime_error("dnnl_sgemm failed with status " + std::to_string(status));
}

struct DnnlLinearFunction : public torch::autograd::Function<DnnlLinearFunction> {
  // x [N, in], weight [out, in], bias [out] or an empty tensor for none (autograd functions take no
  // undefined inputs), all contiguous float32 CPU: x W^T + b
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                               const torch::Tensor& weight, const torch::Tensor& bias) {
    const int64_t n = x.size(0), in = x.size(1), out = weight.size(0);
    const bool has_bias = bias.numel() > 0;
    torch::Tensor y;
    if (has_bias) {
      y = bias.unsqueeze(0).expand({n, out}).contiguous();
    } else {
      y = torch::empty({n, out}, x.options());
    }
    sgemm('N', 'T', n, out, in, x.data_ptr<float>(), in, weight.data_ptr<float>(), in, has_bias ? 1.0f : 0.0f,
          y.data_ptr<float>(), out);
    ctx->save_for_backward({x, weight});
    ctx->saved_data["has_bias"] = has_bias;
    return y;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& x = saved[0];
    const auto& weight = saved[1];
    const auto g = grads[0].contiguous();
    const int64_t n = x.size(0), in = x.size(1), out = weight.size(0);
    torch::Tensor dx, dw, db;
    if (ctx->needs_input_grad(0)) {
      dx = torch::empty({n, in}, x.options());  // g [N, out] W [out, in]
      sgemm('N', 'N', n, in, out, g.data_ptr<float>(), out, weight.data_ptr<float>(), in, 0.0f, dx.data_ptr<float>(),
            in);
    }
    if (ctx->needs_input_grad(1)) {
      dw = torch::empty({out, in}, x.options());  // g^T [out, N] x [N, in]
      sgemm('T', 'N', out, in, n, g.data_ptr<float>(), out, x.data_ptr<float>(), in, 0.0f, dw.data_ptr<float>(), in);
    }
    if (ctx->saved_data["has_bias"].toBool() && ctx->needs_input_grad(2)) db = g.sum(0);
    return {dx, dw, db};
  }
};

bool& dnnl_linear_enabled() {
  static bool enabled = true;
  return enabled;
}

}  // namespace

void set_dnnl_linear(bool enabled) { dnnl_linear_enabled() = enabled; }
bool dnnl_linear() { return dnnl_linear_enabled(); }
#else
void set_dnnl_linear(bool) {}
bool dnnl_linear() { return false; }
#endif

torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x) {
  const auto& w = layer->weight;
  const auto& b = layer->bias;
#ifdef LIDARAD_HAVE_DNNL
  // below kDnnlMinRows rows (act() at batch 1, the posterior pass at batch B) oneDNN's per-call
  // set-up costs more than the product
  constexpr int64_t kDnnlMinRows = 64;
  if (dnnl_linear() && x.device().is_cpu() && x.scalar_type() == torch::kFloat32 && w.scalar_type() == torch::kFloat32 &&
      x.dim() >= 1 && x.numel() >= kDnnlMinRows * x.size(-1)) {
    const int64_t in = x.size(-1);
    auto lead = x.sizes().vec();
    lead.back() = w.size(0);
    const auto flat = x.reshape({-1, in}).contiguous();
    const auto bias = b.defined() ? b.contiguous() : torch::empty({0}, w.options());
    return DnnlLinearFunction::apply(flat, w.contiguous(), bias).reshape(lead);
  }
#endif
  return torch::nn::functional::linear(x, w, b);
}

RMSNormImpl::RMSNormImpl(int64_t dim, double eps) : eps_(eps) {
  scale = register_parameter("scale", torch::ones({dim}));
}

torch::Tensor RMSNormImpl::forward(const torch::Tensor& x) { return rms_norm(x, scale, eps_); }

MLPImpl::MLPImpl(int64_t in_dim, int64_t units, int layers) : out_dim_(layers > 0 ? units : in_dim) {
  if (layers < 0) throw std::invalid_argument("MLP: layers must be >= 0, got " + std::to_string(layers));
  int64_t d = in_dim;
  for (int i = 0; i < layers; ++i) {
    auto lin = register_module("linear" + std::to_string(i), torch::nn::Linear(d, units));
    init_linear_(lin);
    linears_.push_back(lin);
    norms_.push_back(register_module("norm" + std::to_string(i), RMSNorm(units)));
    d = units;
  }
}

torch::Tensor MLPImpl::forward(torch::Tensor x) {
  for (size_t i = 0; i < linears_.size(); ++i) x = torch::silu(norms_[i](linear(linears_[i], x)));
  return x;
}

BlockLinearImpl::BlockLinearImpl(int64_t in_dim, int64_t out_dim, int64_t blocks)
    : in_dim_(in_dim), out_dim_(out_dim), blocks_(blocks) {
  if (blocks <= 0 || in_dim % blocks != 0 || out_dim % blocks != 0) {
    throw std::invalid_argument("BlockLinear: in (" + std::to_string(in_dim) + ") and out (" +
                                std::to_string(out_dim) + ") must be divisible by blocks (" +
                                std::to_string(blocks) + ")");
  }
  weight = register_parameter("weight", torch::empty({blocks, in_dim / blocks, out_dim / blocks}));
  bias = register_parameter("bias", torch::zeros({out_dim}));
  trunc_normal_(weight, in_dim / blocks);
}

torch::Tensor BlockLinearImpl::forward(const torch::Tensor& x) {
  auto lead = x.sizes().vec();
  lead.pop_back();
  const int64_t n = x.numel() / in_dim_;
  // [N, G, in/G] -> [G, N, in/G] @ [G, in/G, out/G] -> [G, N, out/G] -> [N, out]
  auto xb = x.reshape({n, blocks_, in_dim_ / blocks_}).transpose(0, 1);
  auto y = torch::bmm(xb, weight).transpose(0, 1).reshape({n, out_dim_}) + bias;
  lead.push_back(out_dim_);
  return y.reshape(lead);
}

torch::Tensor symlog(const torch::Tensor& x) { return torch::sign(x) * torch::log1p(torch::abs(x)); }

torch::Tensor symexp(const torch::Tensor& x) { return torch::sign(x) * torch::expm1(torch::abs(x)); }

TwoHot::TwoHot(int64_t num_bins, double low, double high) : num_bins_(num_bins) {
  if (num_bins < 3 || num_bins % 2 == 0) {
    throw std::invalid_argument("TwoHot: num_bins must be odd and >= 3, got " + std::to_string(num_bins));
  }
  auto bins = symexp(torch::linspace(low, high, num_bins, torch::kFloat64));
  if (low == -high) bins = 0.5 * (bins - bins.flip(0));  // exactly antisymmetric, centre bin exactly 0
  bins_ = bins.to(torch::kFloat32);
}

torch::Tensor TwoHot::bins(const torch::Device& device) const { return bins_.to(device); }

namespace {
// the two neighbouring bins of every y and their weights, each [...]
struct TwoHotPair {
  torch::Tensor below, above;      // bin indices, long
  torch::Tensor w_below, w_above;  // weights, float32, summing to 1
};

TwoHotPair twohot_pair(const torch::Tensor& bins_cpu, int64_t k, const torch::Tensor& y_in) {
  torch::NoGradGuard no_grad;
  const auto y = y_in.detach().to(torch::kFloat32).contiguous();
  const auto bins = bins_cpu.to(y.device());
  // below = number of bins <= y minus one; above = first bin > y
  const auto count_le = torch::searchsorted(bins, y, /*out_int32=*/false, /*right=*/true);
  const auto below = (count_le - 1).clamp(0, k - 1);
  const auto above = count_le.clamp(0, k - 1);
  const auto equal = below == above;
  const auto b_lo = bins.index({below}), b_hi = bins.index({above});
  const auto ones = torch::ones_like(y);
  const auto dist_below = torch::where(equal, ones, torch::abs(b_lo - y));
  const auto dist_above = torch::where(equal, ones, torch::abs(b_hi - y));
  const auto total = dist_below + dist_above;
  return {below, above, dist_above / total, dist_below / total};
}
}  // namespace

torch::Tensor TwoHot::encode(const torch::Tensor& y) const {
  torch::NoGradGuard no_grad;
  const auto p = twohot_pair(bins_, num_bins_, y);
  auto shape = y.sizes().vec();
  shape.push_back(num_bins_);
  auto w = torch::zeros(shape, y.options().dtype(torch::kFloat32));
  w.scatter_add_(-1, p.below.unsqueeze(-1), p.w_below.unsqueeze(-1));
  w.scatter_add_(-1, p.above.unsqueeze(-1), p.w_above.unsqueeze(-1));
  return w;
}

torch::Tensor TwoHot::mean(const torch::Tensor& logits) const {
  const auto probs = torch::softmax(logits, -1);
  const auto bins = bins_.to(logits.device());
  const int64_t m = (num_bins_ - 1) / 2;
  using torch::indexing::Slice;
  const auto p_lo = probs.index({"...", Slice(0, m)});
  const auto p_mid = probs.index({"...", Slice(m, m + 1)});
  const auto p_hi = probs.index({"...", Slice(m + 1, torch::indexing::None)});
  const auto b_lo = bins.index({Slice(0, m)});
  const auto b_mid = bins.index({Slice(m, m + 1)});
  const auto b_hi = bins.index({Slice(m + 1, torch::indexing::None)});
  // pair bin m-1-i with bin m+1+i, so equal probabilities cancel exactly
  const auto pairs = (p_lo * b_lo).flip(-1) + p_hi * b_hi;
  return (p_mid * b_mid).sum(-1) + pairs.sum(-1);
}

torch::Tensor TwoHot::loss(const torch::Tensor& logits, const torch::Tensor& y) const {
  // -(w_below * log p[below] + w_above * log p[above]): the same as -sum(encode(y) * log p)
  // without building the [..., K] target
  const auto p = twohot_pair(bins_, num_bins_, y);
  const auto logp = torch::log_softmax(logits, -1);
  const auto lo = logp.gather(-1, p.below.unsqueeze(-1)).squeeze(-1);
  const auto hi = logp.gather(-1, p.above.unsqueeze(-1)).squeeze(-1);
  return -(p.w_below.to(logits.dtype()) * lo + p.w_above.to(logits.dtype()) * hi);
}

torch::Tensor unimix_log_probs(const torch::Tensor& logits, double unimix) {
  if (unimix <= 0.0) return torch::log_softmax(logits, -1);
  const double c = static_cast<double>(logits.size(-1));
  const auto probs = (1.0 - unimix) * torch::softmax(logits, -1) + unimix / c;
  return torch::log(probs);
}

torch::Tensor sample_onehot_st(const torch::Tensor& log_probs) {
  const auto probs = log_probs.exp();
  const int64_t c = probs.size(-1);
  const auto flat = probs.detach().reshape({-1, c});
  const auto idx = torch::multinomial(flat, 1, true).squeeze(-1);
  const auto onehot = torch::nn::functional::one_hot(idx, c).to(probs.dtype()).reshape(probs.sizes());
  return onehot + probs - probs.detach();
}

torch::Tensor mode_onehot_st(const torch::Tensor& log_probs) {
  const auto probs = log_probs.exp();
  const int64_t c = probs.size(-1);
  const auto idx = probs.detach().argmax(-1);
  const auto onehot = torch::nn::functional::one_hot(idx, c).to(probs.dtype());
  return onehot + probs - probs.detach();
}

torch::Tensor categorical_kl(const torch::Tensor& log_p, const torch::Tensor& log_q) {
  return (log_p.exp() * (log_p - log_q)).sum({-2, -1});
}

torch::Tensor free_bits(const torch::Tensor& kl, double free_nats) { return torch::clamp_min(kl, free_nats); }

BoundedNormal BoundedNormal::from_head(const torch::Tensor& out, double min_std, double max_std) {
  const auto parts = out.chunk(2, -1);
  return BoundedNormal{torch::tanh(parts[0]), (max_std - min_std) * torch::sigmoid(parts[1] + 2.0) + min_std};
}

torch::Tensor BoundedNormal::sample() const { return mean + std * torch::randn_like(mean); }

torch::Tensor BoundedNormal::log_prob(const torch::Tensor& x) const {
  const double log_sqrt_2pi = 0.5 * std::log(2.0 * M_PI);
  const auto z = (x - mean) / std;
  return (-0.5 * z.pow(2) - torch::log(std) - log_sqrt_2pi).sum(-1);
}

torch::Tensor BoundedNormal::entropy() const {
  const double c = 0.5 + 0.5 * std::log(2.0 * M_PI);
  return (torch::log(std) + c).sum(-1);
}

torch::Tensor Bernoulli::log_prob(const torch::Tensor& target) const {
  // log sigmoid(l) = -softplus(-l), log(1 - sigmoid(l)) = -softplus(l)
  return -(target * torch::softplus(-logit) + (1.0 - target) * torch::softplus(logit));
}

}  // namespace lidarad::model::wm
