#include "model/model_free_util.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>

#include "model/checkpoint.h"

namespace lidarad::model {

MlpActivation parse_mlp_activation(const std::string& name) {
  if (name == "relu") return MlpActivation::kReLU;
  if (name == "tanh") return MlpActivation::kTanh;
  throw std::invalid_argument("activation: expected 'relu' or 'tanh', got '" + name + "'");
}

std::string mlp_activation_name(MlpActivation activation) {
  return activation == MlpActivation::kReLU ? "relu" : "tanh";
}

MlpImpl::MlpImpl(int64_t in_dim, const std::vector<int64_t>& hidden, int64_t out_dim, MlpActivation activation,
                 bool layer_norm)
    : activation_(activation) {
  if (in_dim <= 0 || out_dim <= 0) throw std::invalid_argument("Mlp: input and output sizes must be positive");
  int64_t prev = in_dim;
  std::vector<int64_t> sizes = hidden;
  sizes.push_back(out_dim);
  for (size_t i = 0; i < sizes.size(); ++i) {
    if (sizes[i] <= 0) throw std::invalid_argument("Mlp: hidden sizes must be positive");
    layers_.push_back(register_module("fc" + std::to_string(i), torch::nn::Linear(prev, sizes[i])));
    if (layer_norm && i + 1 < sizes.size())
      norms_.push_back(register_module("ln" + std::to_string(i),
                                       torch::nn::LayerNorm(torch::nn::LayerNormOptions({sizes[i]}))));
    prev = sizes[i];
  }
}

torch::ScalarType parse_compute_dtype(const std::string& name) {
  if (name == "float32") return torch::kFloat32;
  if (name == "bfloat16") return torch::kBFloat16;
  throw std::invalid_argument("unknown compute dtype '" + name + "' (expected float32 or bfloat16)");
}

void MlpImpl::set_compute_dtype(torch::ScalarType dtype) {
  if (dtype != torch::kFloat32 && dtype != torch::kBFloat16)
    throw std::invalid_argument("Mlp: the compute dtype must be float32 or bfloat16");
  compute_dtype_ = dtype;
}

namespace {

// y = x W^T + b with x in bfloat16 and W, b float32 parameters of which `w16` / `b16` are bfloat16
// copies: the products run in bfloat16 (forward and backward) and W's and b's gradients come back
// in float32. Written as a custom function with cached copies rather than as
// `linear(x, W.to(bf16), b.to(bf16))` because LibTorch 1.13's float32 -> bfloat16 casts, made on
// every forward, ate the whole gain: bench_model_sac_update ran 82-91 updates/s that way against
// 81-97 in float32 and 109-116 with the copies made once per parameter update
// (MlpImpl::low_precision_copy), side by side on 2026-12-25.
// `weight` may be a view of a parameter (columns of it, for MlpImpl::forward_with_head), whose
// gradient autograd then scatters into it.
struct Bf16Linear : torch::autograd::Function<Bf16Linear> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x16,
                               const torch::Tensor& /*weight*/, const torch::Tensor& /*bias*/,
                               const torch::Tensor& w16, const torch::Tensor& b16) {
    ctx->save_for_backward({x16, w16});
    return torch::addmm(b16, x16, w16.t());
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor& g = grad_out[0];  // [B, out], bfloat16
    torch::Tensor grad_x, grad_w, grad_b;
    if (ctx->needs_input_grad(0)) grad_x = g.mm(saved[1]);
    if (ctx->needs_input_grad(1)) grad_w = g.t().mm(saved[0]).to(torch::kFloat32);
    if (ctx->needs_input_grad(2)) grad_b = g.sum({0}, false, torch::kFloat32);
    return {grad_x, grad_w, grad_b, torch::Tensor(), torch::Tensor()};
  }
};

// y = x W^T without bias, as Bf16Linear (autograd functions take no undefined inputs); `weight` is
// a view of a parameter's columns (MlpImpl::head_product).
struct Bf16Product : torch::autograd::Function<Bf16Product> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x16,
                               const torch::Tensor& /*weight*/, const torch::Tensor& w16) {
    ctx->save_for_backward({x16, w16});
    return x16.mm(w16.t());
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor& g = grad_out[0];
    torch::Tensor grad_x, grad_w;
    if (ctx->needs_input_grad(0)) grad_x = g.mm(saved[1]);
    if (ctx->needs_input_grad(1)) grad_w = g.t().mm(saved[0]).to(torch::kFloat32);
    return {grad_x, grad_w, torch::Tensor()};
  }
};

}  // namespace

const torch::Tensor& MlpImpl::low_precision_copy(const torch::Tensor& param, LowPrecisionCopy& copy, int64_t col0,
                                                  int64_t cols) const {
  // a parameter changes in place (optimiser step, Polyak update, checkpoint load), which bumps its
  // version counter, or is replaced, which changes its storage
  if (!copy.value.defined() || copy.version != param._version() || copy.data != param.data_ptr() ||
      copy.col0 != col0 || copy.cols != cols) {
    torch::NoGradGuard no_grad;
    copy.value = (cols > 0 ? param.narrow(1, col0, cols) : param).to(compute_dtype_).contiguous();
    copy.version = param._version();
    copy.data = param.data_ptr();
    copy.col0 = col0;
    copy.cols = cols;
  }
  return copy.value;
}

torch::Tensor MlpImpl::activate(const torch::Tensor& h, size_t i) {
  torch::Tensor x = h;
  if (!norms_.empty()) {
    x = h.scalar_type() == torch::kFloat32 ? norms_[i]->forward(h)
                                          : norms_[i]->forward(h.to(torch::kFloat32)).to(h.scalar_type());
  }
  return activation_ == MlpActivation::kReLU ? torch::relu(x) : torch::tanh(x);
}

torch::Tensor MlpImpl::forward_from(torch::Tensor h, size_t first) {
  if (compute_dtype_ == torch::kFloat32) {
    for (size_t i = first; i < layers_.size(); ++i) {
      h = layers_[i]->forward(h);
      if (i + 1 < layers_.size()) h = activate(h, i);
    }
    return h;
  }
  copies_.resize(2 * layers_.size());
  for (size_t i = first; i < layers_.size(); ++i) {
    const torch::Tensor& w = layers_[i]->weight;
    const torch::Tensor& b = layers_[i]->bias;
    h = Bf16Linear::apply(h, w, b, low_precision_copy(w, copies_[2 * i]), low_precision_copy(b, copies_[2 * i + 1]));
    if (i + 1 < layers_.size()) h = activate(h, i);
  }
  return h.to(torch::kFloat32);
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) {
  return forward_from(compute_dtype_ == torch::kFloat32 ? x : x.to(compute_dtype_), 0);
}

torch::Tensor MlpImpl::head_product(const torch::Tensor& x_head) {
  const torch::Tensor& w = layers_[0]->weight;  // [hidden0, in]
  const int64_t k = x_head.dim() == 2 ? x_head.size(1) : -1;
  if (k <= 0 || k >= w.size(1))
    throw std::invalid_argument("Mlp::head_product: expected [B, k] with 0 < k < " + std::to_string(w.size(1)) +
                                ", got " + std::to_string(x_head.dim()) + " dimensions of which the last is " +
                                std::to_string(x_head.dim() > 0 ? x_head.size(-1) : 0));
  head_cols_ = k;
  if (compute_dtype_ == torch::kFloat32) return x_head.mm(w.narrow(1, 0, k).t());
  return Bf16Product::apply(x_head.to(compute_dtype_), w.narrow(1, 0, k), low_precision_copy(w, head_copy_, 0, k));
}

torch::Tensor MlpImpl::forward_with_head(const torch::Tensor& head, const torch::Tensor& x_tail) {
  const torch::Tensor& w = layers_[0]->weight;
  const torch::Tensor& b = layers_[0]->bias;
  const int64_t m = x_tail.dim() == 2 ? x_tail.size(1) : -1;
  if (head_cols_ == 0 || m != w.size(1) - head_cols_ || head.dim() != 2 || head.size(1) != w.size(0) ||
      head.size(0) != x_tail.size(0) || head.scalar_type() != compute_dtype_)
    throw std::invalid_argument("Mlp::forward_with_head: expected head [B, " + std::to_string(w.size(0)) +
                                "] from head_product of [B, k] and x_tail [B, " + std::to_string(w.size(1)) +
                                " - k]" + (head_cols_ > 0 ? " with k = " + std::to_string(head_cols_) : std::string()));
  const int64_t k = w.size(1) - m;
  torch::Tensor h;
  if (compute_dtype_ == torch::kFloat32) {
    h = head + torch::addmm(b, x_tail, w.narrow(1, k, m).t());
  } else {
    copies_.resize(2 * layers_.size());
    h = head + Bf16Linear::apply(x_tail.to(compute_dtype_), w.narrow(1, k, m), b, low_precision_copy(w, tail_copy_, k, m),
                                 low_precision_copy(b, copies_[1]));
  }
  return forward_from(layers_.size() > 1 ? activate(h, 0) : h, 1);
}

void MlpImpl::orthogonal_init(double hidden_gain, double output_gain) {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < layers_.size(); ++i) {
    torch::nn::init::orthogonal_(layers_[i]->weight, i + 1 < layers_.size() ? hidden_gain : output_gain);
    torch::nn::init::zeros_(layers_[i]->bias);
  }
}

RunningMeanStd::RunningMeanStd(int dim) {
  if (dim <= 0) throw std::invalid_argument("RunningMeanStd: dimension must be positive");
  mean_.assign(static_cast<size_t>(dim), 0.0);
  var_.assign(static_cast<size_t>(dim), 1.0);
}

void RunningMeanStd::update(const std::vector<float>& x) {
  if (x.size() != mean_.size())
    throw std::invalid_argument("RunningMeanStd: expected " + std::to_string(mean_.size()) + " values, got " +
                                std::to_string(x.size()));
  // merge (mean, var, count) with a batch of one sample (batch var 0)
  const double total = count_ + 1.0;
  for (size_t i = 0; i < mean_.size(); ++i) {
    const double delta = static_cast<double>(x[i]) - mean_[i];
    const double m2 = var_[i] * count_ + delta * delta * count_ / total;
    mean_[i] += delta / total;
    var_[i] = m2 / total;
  }
  count_ = total;
}

std::vector<float> RunningMeanStd::normalize(const std::vector<float>& x, double clip) const {
  if (x.size() != mean_.size())
    throw std::invalid_argument("RunningMeanStd: expected " + std::to_string(mean_.size()) + " values, got " +
                                std::to_string(x.size()));
  std::vector<float> out(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    const double z = (static_cast<double>(x[i]) - mean_[i]) / std::sqrt(var_[i] + 1e-8);
    out[i] = static_cast<float>(std::clamp(z, -clip, clip));
  }
  return out;
}

void RunningMeanStd::save(torch::serialize::OutputArchive& archive, const std::string& prefix) const {
  const auto opts = torch::TensorOptions().dtype(torch::kFloat64);
  archive.write(prefix + "/mean", torch::tensor(mean_, opts));
  archive.write(prefix + "/var", torch::tensor(var_, opts));
  archive.write(prefix + "/count", torch::tensor({count_}, opts));
}

void RunningMeanStd::load(torch::serialize::InputArchive& archive, const std::string& prefix) {
  torch::Tensor mean, var, count;
  archive.read(prefix + "/mean", mean);
  archive.read(prefix + "/var", var);
  archive.read(prefix + "/count", count);
  if (mean.numel() != static_cast<int64_t>(mean_.size()) || var.numel() != mean.numel() || count.numel() != 1)
    throw std::runtime_error("RunningMeanStd: checkpoint statistics under '" + prefix + "' have dimension " +
                             std::to_string(mean.numel()) + ", expected " + std::to_string(mean_.size()));
  mean = mean.to(torch::kFloat64).contiguous();
  var = var.to(torch::kFloat64).contiguous();
  std::copy(mean.data_ptr<double>(), mean.data_ptr<double>() + mean.numel(), mean_.begin());
  std::copy(var.data_ptr<double>(), var.data_ptr<double>() + var.numel(), var_.begin());
  count_ = count.to(torch::kFloat64).item<double>();
}

void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  if (!(tau >= 0.0 && tau <= 1.0)) throw std::invalid_argument("soft_update: tau must lie in [0, 1]");
  torch::NoGradGuard no_grad;
  auto blend = [tau](torch::OrderedDict<std::string, torch::Tensor> dst,
                     const torch::OrderedDict<std::string, torch::Tensor>& src) {
    if (dst.size() != src.size()) throw std::invalid_argument("soft_update: modules have different parameter sets");
    for (auto& item : dst) {
      const torch::Tensor* s = src.find(item.key());
      if (s == nullptr || !s->sizes().equals(item.value().sizes()))
        throw std::invalid_argument("soft_update: parameter '" + item.key() + "' missing or of different shape");
      if (tau == 1.0)
        item.value().copy_(*s);
      else
        item.value().mul_(1.0 - tau).add_(*s, tau);
    }
  };
  blend(target.named_parameters(), source.named_parameters());
  blend(target.named_buffers(), source.named_buffers());
}

torch::Device parse_device(const std::string& name) {
  if (name == "cpu") return torch::Device(torch::kCPU);
  if (name.rfind("cuda", 0) == 0) {
    if (!torch::cuda::is_available())
      throw std::invalid_argument("device '" + name + "' requested but no CUDA device is available");
    try {
      return torch::Device(name);
    } catch (const c10::Error&) {
      throw std::invalid_argument("device: expected 'cpu', 'cuda' or 'cuda:N', got '" + name + "'");
    }
  }
  throw std::invalid_argument("device: expected 'cpu', 'cuda' or 'cuda:N', got '" + name + "'");
}

void with_seeded_default_generator(uint64_t seed, const std::function<void()>& init) {
  auto gen = at::detail::getDefaultCPUGenerator();
  torch::Tensor saved;
  {
    std::lock_guard<std::mutex> lock(gen.mutex());
    saved = gen.get_state();
    gen.set_current_seed(seed);
  }
  try {
    init();
  } catch (...) {
    std::lock_guard<std::mutex> lock(gen.mutex());
    gen.set_state(saved);
    throw;
  }
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(saved);
}

GeneratorScope::GeneratorScope(at::Generator& gen) : gen_(gen) {
  auto def = at::detail::getDefaultCPUGenerator();
  torch::Tensor own;
  {
    std::lock_guard<std::mutex> lock(gen_.mutex());
    own = gen_.get_state();
  }
  std::lock_guard<std::mutex> lock(def.mutex());
  saved_ = def.get_state();
  def.set_state(own);
}

GeneratorScope::~GeneratorScope() {
  auto def = at::detail::getDefaultCPUGenerator();
  torch::Tensor advanced;
  {
    std::lock_guard<std::mutex> lock(def.mutex());
    advanced = def.get_state();
    def.set_state(saved_);
  }
  std::lock_guard<std::mutex> lock(gen_.mutex());
  gen_.set_state(advanced);
}

bool gradients_finite(const std::vector<torch::Tensor>& parameters) {
  // One pass per gradient, no temporaries: the sum of g * 0 over a float32 gradient is 0 when every
  // element is finite (no overflow is possible) and NaN when any is inf or NaN; `omp simd` lets the
  // loop vectorise (the order of the additions does not matter here). g.sum(kFloat64), used before,
  // cast each gradient to a double copy first.
  float acc = 0.0f;
  for (const auto& p : parameters) {
    const auto& g = p.grad();
    if (!g.defined()) continue;
    if (g.scalar_type() != torch::kFloat32 || !g.is_contiguous() || !g.device().is_cpu()) {
      if (!g.isfinite().all().item<bool>()) return false;
      continue;
    }
    const float* __restrict__ x = g.data_ptr<float>();
    const int64_t n = g.numel();
    float part = 0.0f;
#pragma omp simd reduction(+ : part)
    for (int64_t i = 0; i < n; ++i) part += x[i] * 0.0f;
    acc += part;
  }
  return acc == 0.0f;
}

void write_generator(torch::serialize::OutputArchive& archive, const std::string& key, at::Generator& gen) {
  std::lock_guard<std::mutex> lock(gen.mutex());
  archive.write(key, gen.get_state());
}

void read_generator(torch::serialize::InputArchive& archive, const std::string& key, at::Generator& gen) {
  torch::Tensor state;
  archive.read(key, state);
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(state);
}

void write_module(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& module) {
  torch::serialize::OutputArchive sub;
  module.save(sub);
  archive.write(key, sub);
}

void read_module(torch::serialize::InputArchive& archive, const std::string& key, torch::nn::Module& module,
                 const torch::Device& device) {
  torch::serialize::InputArchive sub;
  if (!archive.try_read(key, sub)) throw std::runtime_error("checkpoint: missing module '" + key + "'");
  load_module_checked(module, sub, "module '" + key + "'");
  module.to(device);
}

void write_optimizer(torch::serialize::OutputArchive& archive, const std::string& key,
                     const torch::optim::Optimizer& optimizer) {
  torch::serialize::OutputArchive sub;
  optimizer.save(sub);
  archive.write(key, sub);
}

void read_optimizer(torch::serialize::InputArchive& archive, const std::string& key,
                    torch::optim::Optimizer& optimizer) {
  torch::serialize::InputArchive sub;
  if (!archive.try_read(key, sub)) throw std::runtime_error("checkpoint: missing optimiser state '" + key + "'");
  optimizer.load(sub);
}

}  // namespace lidarad::model
