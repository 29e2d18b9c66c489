// Pieces shared by the model-free baselines (SAC, PPO): MLP builder, running observation
// statistics, target-network updates, device parsing, gradient checks.
#pragma once

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>


namespace lidarad::model {

/// Hidden-layer non-linearity of an Mlp.
enum class MlpActivation { kReLU, kTanh };

/// Parses "relu" / "tanh"; throws std::invalid_argument for anything else.
MlpActivation parse_mlp_activation(const std::string& name);

/// The lower-case name of `activation` ("relu" / "tanh").
std::string mlp_activation_name(MlpActivation activation);

/// Parses the dtype of an Mlp's matrix products: "float32" (torch::kFloat32) or "bfloat16"
/// (torch::kBFloat16); throws std::invalid_argument naming `name` for anything else.
torch::ScalarType parse_compute_dtype(const std::string& name);

/// A fully connected network in -> hidden[0] -> ... -> hidden[n-1] -> out, with the activation
/// after every hidden layer and a linear output. With `layer_norm` every hidden layer's output is
/// layer-normalised (learned gain and bias, LibTorch's LayerNorm, eps 1e-5) before its activation:
/// Linear -> LayerNorm -> activation, the critic of Ball et al. 2023 (RLPD), which bounds how far
/// a critic's values extrapolate from the states it was trained on.
///
/// Input [B, in], output [B, out]. Layers are registered as "fc0", "fc1", ... (and the norms as
/// "ln0", "ln1", ...) so two Mlps of the same shape have the same parameter names (soft_update
/// relies on it). The norms run in float32 for either compute dtype.
///
/// The compute dtype (set_compute_dtype, float32 by default) is the dtype of the layers' matrix
/// products, forward and backward. With bfloat16 the input is cast to bfloat16, each layer
/// multiplies by a bfloat16 copy of its weight and bias (oneDNN's bf16 GEMM on CPU, which
/// accumulates in float32; the copy is remade whenever the parameter has changed), the activations
/// between layers stay bfloat16 and the output is cast back to float32. The parameters, their
/// gradients and whatever optimiser holds them stay float32. This is mixed precision without loss
/// scaling: bfloat16 has float32's exponent range. A copy counts as changed when its parameter's
/// version counter or storage has: in-place updates through the tensor itself (torch::optim::Adam's
/// step, soft_update, copy_, a checkpoint load) are seen; an update through `param.data()`, which has
/// its own version counter (torch::optim::SGD's step in LibTorch 1.13), is not.
class MlpImpl : public torch::nn::Module {
 public:
  /// Builds the layers with LibTorch's default (Kaiming-uniform) initialisation.
  MlpImpl(int64_t in_dim, const std::vector<int64_t>& hidden, int64_t out_dim, MlpActivation activation,
          bool layer_norm = false);

  /// [B, in] -> [B, out]; float32 output for either compute dtype.
  torch::Tensor forward(const torch::Tensor& x);

  /// The first layer's product with the input's leading columns, without its bias:
  /// x_head [B, k] -> x_head W[:, :k]^T [B, hidden0], in the compute dtype (0 < k < in). With
  /// forward_with_head it computes forward(cat(x_head, x_tail)) so that several inputs sharing
  /// x_head pay its product once: SAC's critics see the same observation with the replayed and
  /// the policy's action (for SAC's sizes the head is 259 of 261 input columns, half of a
  /// critic's multiply-adds).
  torch::Tensor head_product(const torch::Tensor& x_head);

  /// forward(cat(x_head, x_tail)) from head = head_product(x_head) [B, hidden0] and x_tail
  /// [B, in - k] -> [B, out], float32, k that of the last head_product (std::invalid_argument
  /// otherwise). Gradients reach the parameters through both parts and
  /// x_tail; pass head.detach() to keep the head's product out of a backward pass.
  torch::Tensor forward_with_head(const torch::Tensor& head, const torch::Tensor& x_tail);

  /// torch::kFloat32 (default) or torch::kBFloat16; throws std::invalid_argument for others.
  void set_compute_dtype(torch::ScalarType dtype);
  torch::ScalarType compute_dtype() const { return compute_dtype_; }

  /// Re-initialises every layer orthogonally (biases zero): hidden layers with `hidden_gain`, the
  /// output layer with `output_gain` (the PPO convention: sqrt(2), then 0.01 for the policy mean
  /// and 1.0 for the value). Uses LibTorch's default generator.
  void orthogonal_init(double hidden_gain, double output_gain);

 private:
  /// A parameter's copy in the compute dtype, and the version and storage it was made from.
  struct LowPrecisionCopy {
    torch::Tensor value;
    int64_t version = -1;
    const void* data = nullptr;
    int64_t col0 = 0, cols = 0;  ///< the columns copied (cols 0: all)
  };
  /// `param` (or its columns [col0, col0 + cols) when cols > 0) in the compute dtype, contiguous,
  /// remade when `param` changed since `copy` was made or the columns asked differ.
  const torch::Tensor& low_precision_copy(const torch::Tensor& param, LowPrecisionCopy& copy, int64_t col0 = 0,
                                          int64_t cols = 0) const;
  /// Hidden layer i's output h (the compute dtype) after its norm (with layer_norm) and activation.
  torch::Tensor activate(const torch::Tensor& h, size_t i);
  /// The layers from `first` on, applied to h (the compute dtype), output float32.
  torch::Tensor forward_from(torch::Tensor h, size_t first);

  std::vector<torch::nn::Linear> layers_;
  std::vector<torch::nn::LayerNorm> norms_;  ///< one per hidden layer with layer_norm, else empty
  MlpActivation activation_;
  torch::ScalarType compute_dtype_ = torch::kFloat32;
  std::vector<LowPrecisionCopy> copies_;  ///< weight, bias of layer 0, then of layer 1, ... (bfloat16 only)
  LowPrecisionCopy head_copy_, tail_copy_;  ///< layer 0's weight columns for head_product / forward_with_head
  int64_t head_cols_ = 0;                   ///< k of the last head_product (0: none yet)
};
TORCH_MODULE(Mlp);

/// Per-component running mean and variance of a vector stream (Chan et al. parallel update).
///
/// Starts at mean 0, variance 1 and a pseudo-count of 1e-4 (the gym NormalizeObservation
/// convention), so the first real sample dominates immediately. Statistics are kept in double.
class RunningMeanStd {
 public:
  /// `dim` components; throws std::invalid_argument when dim <= 0.
  explicit RunningMeanStd(int dim);

  /// Adds one sample ([dim]); throws std::invalid_argument on a size mismatch.
  void update(const std::vector<float>& x);

  /// clip((x - mean) / sqrt(var + 1e-8), -clip, clip) for one sample ([dim]).
  std::vector<float> normalize(const std::vector<float>& x, double clip) const;

  int dim() const { return static_cast<int>(mean_.size()); }
  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& var() const { return var_; }
  double count() const { return count_; }

  /// Stores the statistics in `archive` under "<prefix>/mean", "/var", "/count".
  void save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;

  /// Restores statistics written by save(); throws std::runtime_error on a dimension mismatch.
  void load(torch::serialize::InputArchive& archive, const std::string& prefix);

 private:
  std::vector<double> mean_;
  std::vector<double> var_;
  double count_ = 1e-4;
};

/// Polyak averaging: target <- (1 - tau) * target + tau * source, for every parameter and buffer,
/// matched by name. tau = 1 copies the source. Throws std::invalid_argument when tau is outside
/// [0, 1] or the two modules' parameter names or shapes differ.
void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau);

/// "cpu" or "cuda" (also "cuda:N"); throws std::invalid_argument for anything else, and for
/// "cuda" when LibTorch was built without CUDA or sees no device.
torch::Device parse_device(const std::string& name);

/// Runs `init` (typically network construction) with LibTorch's default CPU generator seeded with
/// `seed`, then restores the generator's previous state, so building a seeded agent does not
/// disturb other users of the default generator.
void with_seeded_default_generator(uint64_t seed, const std::function<void()>& init);

/// For its lifetime, code that draws from LibTorch's default CPU generator (torch::randn,
/// Tensor::normal_, multinomial, parameter init, ...) draws from `gen` instead: the default
/// generator takes gen's state on entry; on exit gen keeps the advanced state and the default
/// generator gets its own back. So an agent's random stream is its own, and neither its seed nor
/// its draws touch the process's (model/process_settings.h). Not reentrant for one `gen`.
class GeneratorScope {
 public:
  explicit GeneratorScope(at::Generator& gen);
  ~GeneratorScope();
  GeneratorScope(const GeneratorScope&) = delete;
  GeneratorScope& operator=(const GeneratorScope&) = delete;

 private:
  at::Generator& gen_;
  torch::Tensor saved_;  ///< the default generator's state on entry
};

/// True when every defined gradient of `parameters` is finite (no inf or NaN element); true when
/// none is defined.
bool gradients_finite(const std::vector<torch::Tensor>& parameters);

/// Saves / restores the state of a private CPU generator under `key`.
void write_generator(torch::serialize::OutputArchive& archive, const std::string& key, at::Generator& gen);
void read_generator(torch::serialize::InputArchive& archive, const std::string& key, at::Generator& gen);

/// Writes a module's parameters and buffers, or an optimiser's state, as a sub-archive under `key`.
void write_module(torch::serialize::OutputArchive& archive, const std::string& key, const torch::nn::Module& module);
void read_module(torch::serialize::InputArchive& archive, const std::string& key, torch::nn::Module& module,
                 const torch::Device& device);
void write_optimizer(torch::serialize::OutputArchive& archive, const std::string& key,
                     const torch::optim::Optimizer& optimizer);
void read_optimizer(torch::serialize::InputArchive& archive, const std::string& key, torch::optim::Optimizer& optimizer);

}  // namespace lidarad::model
