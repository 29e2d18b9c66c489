// Pieces shared by the model-free baselines (SAC, PPO): MLP builder, running observation
// statistics, target-network updates, device parsing, gradient checks and YAML helpers.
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
#include <yaml-cpp/yaml.h>

#include "core/yaml_number.h"

namespace lidarad::model {

/// Hidden-layer non-linearity of an Mlp.
enum class MlpActivation { kReLU, kTanh };

/// Parses "relu" / "tanh"; throws std::invalid_argument for anything else.
MlpActivation parse_mlp_activation(const std::string& name);

/// The lower-case name of `activation` ("relu" / "tanh").
std::string mlp_activation_name(MlpActivation activation);

/// A fully connected network in -> hidden[0] -> ... -> hidden[n-1] -> out, with the activation
/// after every hidden layer and a linear output.
///
/// Input [B, in], output [B, out]. Layers are registered as "fc0", "fc1", ... so two Mlps of the
/// same shape have the same parameter names (soft_update relies on it).
class MlpImpl : public torch::nn::Module {
 public:
  /// Builds the layers with LibTorch's default (Kaiming-uniform) initialisation.
  MlpImpl(int64_t in_dim, const std::vector<int64_t>& hidden, int64_t out_dim, MlpActivation activation);

  /// [B, in] -> [B, out].
  torch::Tensor forward(const torch::Tensor& x);

  /// Re-initialises every layer orthogonally (biases zero): hidden layers with `hidden_gain`, the
  /// output layer with `output_gain` (the PPO convention: sqrt(2), then 0.01 for the policy mean
  /// and 1.0 for the value). Uses LibTorch's default generator.
  void orthogonal_init(double hidden_gain, double output_gain);

 private:
  std::vector<torch::nn::Linear> layers_;
  MlpActivation activation_;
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

/// True when every defined gradient of `parameters` is finite.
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

/// Throws std::invalid_argument("<what>: unknown key '<k>' (known keys: ...)") for the first key of
/// map `node` that is not in `known`; also throws when `node` is neither null nor a map.
void reject_unknown_yaml_keys(const YAML::Node& node, const std::vector<std::string>& known, const std::string& what);

/// Reads `node[key]` into `*value` when present; a conversion failure becomes
/// std::invalid_argument naming `what` and `key`.
template <typename T>
void read_yaml_value(const YAML::Node& node, const std::string& key, const std::string& what, T* value) {
  const YAML::Node child = node[key];
  if (!child) return;
  try {
    *value = child.as<T>();
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(what + ": cannot read key '" + key + "': " + e.what());
  }
}

/// Reads the fields that an options struct lists in `static void fields(Self&, Visitor&)` (one
/// `v("key", self.member)` call per field) from a YAML map: absent keys keep their values, a value
/// of the wrong type throws as read_yaml_value does. `std::optional<double>` fields accept "auto"
/// (unset) or a number.
class YamlFieldReader {
 public:
  YamlFieldReader(const YAML::Node& node, std::string what) : node_(node), what_(std::move(what)) {}
  template <typename T>
  void operator()(const char* key, T& field) {
    read_yaml_value(node_, key, what_, &field);
  }
  void operator()(const char* key, std::optional<double>& field) {
    const YAML::Node child = node_[key];
    if (!child) return;
    if (child.IsScalar() && child.Scalar() == "auto") {
      field.reset();
      return;
    }
    double v = 0.0;
    read_yaml_value(node_, key, what_, &v);
    field = v;
  }

 private:
  YAML::Node node_;
  std::string what_;
};

/// Writes the visited fields into a YAML map, in the order the struct lists them
/// (an unset `std::optional<double>` as "auto").
class YamlFieldWriter {
 public:
  template <typename T>
  void operator()(const char* key, const T& field) {
    node_[key] = field;
  }
  void operator()(const char* key, const double& field) { node_[key] = shortest_double(field); }
  void operator()(const char* key, const std::optional<double>& field) {
    if (field)
      node_[key] = shortest_double(*field);
    else
      node_[key] = "auto";
  }
  const YAML::Node& node() const { return node_; }

 private:
  YAML::Node node_;
};

/// The keys an options struct visits, in order.
class YamlFieldKeys {
 public:
  template <typename T>
  void operator()(const char* key, const T&) {
    keys_.emplace_back(key);
  }
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  std::vector<std::string> keys_;
};

/// Options of type O from a YAML map: unknown keys are rejected (naming `what` and the known
/// keys), absent keys keep O's defaults, and the result is validated. Null gives the defaults.
template <class O>
O options_from_yaml(const YAML::Node& node, const std::string& what) {
  O o;
  YamlFieldKeys keys;
  O::fields(o, keys);
  reject_unknown_yaml_keys(node, keys.keys(), what);
  if (!node || node.IsNull()) return o;
  YamlFieldReader reader(node, what);
  O::fields(o, reader);
  o.validate();
  return o;
}

/// Every field of `o` as a YAML map, in the order O lists them.
template <class O>
YAML::Node options_to_yaml(const O& o) {
  YamlFieldWriter writer;
  O::fields(o, writer);
  return writer.node();
}

}  // namespace lidarad::model
