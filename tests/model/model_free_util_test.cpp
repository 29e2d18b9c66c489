// Tests model/model_free_util.cpp: running statistics, Polyak updates, device parsing, the Mlp's
// compute dtype, YAML key checks.
#include "model/model_free_util.h"

#include <gtest/gtest.h>

#include <limits>

namespace lidarad::model {
namespace {

TEST(RunningMeanStd, MatchesPopulationMomentsAndNormalises) {
  RunningMeanStd rms(2);
  const std::vector<std::vector<float>> xs{{1, 10}, {2, 20}, {3, 30}, {6, 40}};
  for (const auto& x : xs) rms.update(x);
  // mean (3, 25), population variance (3.5, 125); the 1e-4 pseudo-count shifts these by < 1e-3
  EXPECT_NEAR(rms.mean()[0], 3.0, 1e-3);
  EXPECT_NEAR(rms.mean()[1], 25.0, 1e-2);
  EXPECT_NEAR(rms.var()[0], 3.5, 1e-3);
  EXPECT_NEAR(rms.var()[1], 125.0, 1e-1);
  const auto z = rms.normalize({6, 25}, 10.0);
  EXPECT_NEAR(z[0], 3.0 / std::sqrt(3.5), 1e-3);
  EXPECT_NEAR(z[1], 0.0, 1e-3);
  EXPECT_FLOAT_EQ(rms.normalize({1000, 25}, 5.0)[0], 5.0f);
  EXPECT_THROW(rms.update({1.0f}), std::invalid_argument);
}

TEST(RunningMeanStd, SaveLoadRoundTrip) {
  RunningMeanStd a(3), b(3), wrong(2);
  a.update({1, 2, 3});
  a.update({4, 0, -1});
  torch::serialize::OutputArchive out;
  a.save(out, "rms");
  std::stringstream ss;
  out.save_to(ss);
  torch::serialize::InputArchive in;
  in.load_from(ss);
  b.load(in, "rms");
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.var(), a.var());
  EXPECT_EQ(b.count(), a.count());
  EXPECT_THROW(wrong.load(in, "rms"), std::runtime_error);
}

TEST(SoftUpdate, MovesTargetByTau) {
  const std::vector<int64_t> hidden{4};
  Mlp source(3, hidden, 2, MlpActivation::kReLU), target(3, hidden, 2, MlpActivation::kReLU);
  std::vector<torch::Tensor> before;
  for (const auto& p : target->parameters()) before.push_back(p.detach().clone());
  soft_update(*target, *source, 0.25);
  const auto t = target->parameters(), s = source->parameters();
  for (size_t i = 0; i < t.size(); ++i)
    EXPECT_TRUE(torch::allclose(t[i], 0.75 * before[i] + 0.25 * s[i], 1e-6, 1e-7));
  soft_update(*target, *source, 1.0);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_TRUE(torch::equal(t[i], s[i]));
  Mlp other(3, std::vector<int64_t>{5}, 2, MlpActivation::kReLU);
  EXPECT_THROW(soft_update(*other, *source, 0.1), std::invalid_argument);
  EXPECT_THROW(soft_update(*target, *source, 1.5), std::invalid_argument);
}

TEST(ModelFreeUtil, DeviceAndActivation) {
  EXPECT_EQ(parse_device("cpu"), torch::Device(torch::kCPU));
  EXPECT_THROW(parse_device("tpu"), std::invalid_argument);
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(parse_device("cuda"), std::invalid_argument);
  }
  EXPECT_EQ(parse_mlp_activation("tanh"), MlpActivation::kTanh);
  EXPECT_THROW(parse_mlp_activation("gelu"), std::invalid_argument);
}

TEST(Mlp, Bfloat16ComputeKeepsFloat32ParametersAndMatchesFloat32) {
  EXPECT_EQ(parse_compute_dtype("float32"), torch::kFloat32);
  EXPECT_EQ(parse_compute_dtype("bfloat16"), torch::kBFloat16);
  EXPECT_THROW(parse_compute_dtype("float16"), std::invalid_argument);
  torch::manual_seed(5);
  const std::vector<int64_t> hidden{64, 64};
  Mlp fp(20, hidden, 3, MlpActivation::kReLU), bf(20, hidden, 3, MlpActivation::kReLU);
  soft_update(*bf, *fp, 1.0);
  EXPECT_THROW(bf->set_compute_dtype(torch::kFloat16), std::invalid_argument);
  bf->set_compute_dtype(torch::kBFloat16);
  EXPECT_EQ(bf->compute_dtype(), torch::kBFloat16);
  const torch::Tensor x = torch::randn({32, 20});
  const torch::Tensor y_fp = fp->forward(x), y_bf = bf->forward(x);
  EXPECT_EQ(y_bf.scalar_type(), torch::kFloat32);
  // bfloat16 keeps 8 significant bits (relative step 2^-8 = 0.4 %): close, and not bit-equal
  const double rel = ((y_bf - y_fp).norm() / y_fp.norm()).item<double>();
  EXPECT_LT(rel, 0.02);
  EXPECT_GT(rel, 0.0);
  y_fp.pow(2).sum().backward();
  y_bf.pow(2).sum().backward();
  const auto pf = fp->parameters(), pb = bf->parameters();
  ASSERT_EQ(pf.size(), pb.size());
  for (size_t i = 0; i < pf.size(); ++i) {
    EXPECT_EQ(pb[i].scalar_type(), torch::kFloat32);
    ASSERT_TRUE(pb[i].grad().defined());
    EXPECT_EQ(pb[i].grad().scalar_type(), torch::kFloat32);
    const double cos = torch::cosine_similarity(pb[i].grad().flatten(), pf[i].grad().flatten(), 0).item<double>();
    EXPECT_GT(cos, 0.99) << "parameter " << i;
  }
  // the input gradient (SAC's saliency) flows through the bfloat16 products too
  const torch::Tensor xg_fp = x.clone().requires_grad_(true), xg_bf = x.clone().requires_grad_(true);
  fp->forward(xg_fp).sum().backward();
  bf->forward(xg_bf).sum().backward();
  ASSERT_TRUE(xg_bf.grad().defined());
  EXPECT_EQ(xg_bf.grad().scalar_type(), torch::kFloat32);
  EXPECT_GT(torch::cosine_similarity(xg_bf.grad().flatten(), xg_fp.grad().flatten(), 0).item<double>(), 0.99);
  // a parameter changed in place (an optimiser step, a Polyak update) is seen at the next forward
  Mlp moved(20, hidden, 3, MlpActivation::kReLU);
  soft_update(*bf, *moved, 1.0);
  const torch::Tensor y_moved = moved->forward(x);
  EXPECT_LT(((bf->forward(x) - y_moved).norm() / y_moved.norm()).item<double>(), 0.02);
  torch::optim::Adam adam(bf->parameters(), torch::optim::AdamOptions(0.05));
  adam.zero_grad();
  bf->forward(x).pow(2).sum().backward();
  adam.step();
  Mlp stepped(20, hidden, 3, MlpActivation::kReLU);
  soft_update(*stepped, *bf, 1.0);
  const torch::Tensor y_stepped = stepped->forward(x);
  EXPECT_GT((y_stepped - y_moved).norm().item<double>(), 0.1 * y_moved.norm().item<double>());
  EXPECT_LT(((bf->forward(x) - y_stepped).norm() / y_stepped.norm()).item<double>(), 0.02);
}

// With layer_norm every hidden layer is Linear -> LayerNorm -> activation, the norms are parameters
// ("lnI.weight", "lnI.bias") that soft_update and the optimisers see, and the output layer has none.
TEST(Mlp, LayerNormNormalisesEveryHiddenLayer) {
  torch::manual_seed(17);
  const std::vector<int64_t> hidden{16, 8};
  Mlp plain(6, hidden, 2, MlpActivation::kReLU);
  Mlp normed(6, hidden, 2, MlpActivation::kReLU, true);
  const auto names = [](const Mlp& m) {
    std::vector<std::string> out;
    for (const auto& item : m->named_parameters()) out.push_back(item.key());
    return out;
  };
  EXPECT_EQ(names(plain), (std::vector<std::string>{"fc0.weight", "fc0.bias", "fc1.weight", "fc1.bias", "fc2.weight",
                                                    "fc2.bias"}));
  EXPECT_EQ(names(normed), (std::vector<std::string>{"fc0.weight", "fc0.bias", "ln0.weight", "ln0.bias", "fc1.weight",
                                                     "fc1.bias", "ln1.weight", "ln1.bias", "fc2.weight", "fc2.bias"}));
  auto params = normed->named_parameters();
  {
    // gains and biases away from LayerNorm's initial 1 and 0, so that the check below sees them
    torch::NoGradGuard no_grad;
    for (const char* key : {"ln0.weight", "ln0.bias", "ln1.weight", "ln1.bias"}) params[key].uniform_(-1.5, 1.5);
  }
  const torch::Tensor x = torch::randn({5, 6});
  // by hand: (h - mean) / sqrt(var + 1e-5) * gain + bias over each row, the biased variance
  const auto norm = [&](const torch::Tensor& h, const std::string& ln) {
    const torch::Tensor mean = h.mean(-1, true);
    const torch::Tensor var = (h - mean).pow(2).mean(-1, true);
    return (h - mean) / torch::sqrt(var + 1e-5) * params[ln + ".weight"] + params[ln + ".bias"];
  };
  torch::Tensor h = torch::relu(norm(torch::addmm(params["fc0.bias"], x, params["fc0.weight"].t()), "ln0"));
  h = torch::relu(norm(torch::addmm(params["fc1.bias"], h, params["fc1.weight"].t()), "ln1"));
  const torch::Tensor expected = torch::addmm(params["fc2.bias"], h, params["fc2.weight"].t());
  const torch::Tensor y = normed->forward(x);
  EXPECT_LT((y - expected).abs().max().item<double>(), 1e-5);
  // a norm sees only its own row: scaling one sample's first-layer input does not move the others
  const torch::Tensor x2 = x.clone();
  x2[0] *= 3.0;
  EXPECT_LT((normed->forward(x2).narrow(0, 1, 4) - y.narrow(0, 1, 4)).abs().max().item<double>(), 1e-6);
  // soft_update carries the norms; an Mlp without them is a different parameter set
  Mlp target(6, hidden, 2, MlpActivation::kReLU, true);
  soft_update(*target, *normed, 1.0);
  EXPECT_TRUE(torch::allclose(target->forward(x), y));
  EXPECT_THROW(soft_update(*plain, *normed, 1.0), std::invalid_argument);
  // bfloat16 products with float32 norms: close to the float32 network, gradients reach the gains
  Mlp bf(6, hidden, 2, MlpActivation::kReLU, true);
  soft_update(*bf, *normed, 1.0);
  bf->set_compute_dtype(torch::kBFloat16);
  const torch::Tensor y_bf = bf->forward(x);
  EXPECT_EQ(y_bf.scalar_type(), torch::kFloat32);
  EXPECT_LT(((y_bf - y).norm() / y.norm()).item<double>(), 0.03);
  y_bf.sum().backward();
  const torch::Tensor g = bf->named_parameters()["ln1.weight"].grad();
  ASSERT_TRUE(g.defined());
  EXPECT_EQ(g.scalar_type(), torch::kFloat32);
  EXPECT_GT(g.abs().max().item<double>(), 0.0);
}

// (compute dtype, layer_norm)
class MlpHead : public ::testing::TestWithParam<std::tuple<torch::ScalarType, bool>> {};

// forward_with_head(head_product(x_head), x_tail) is forward(cat(x_head, x_tail)): the same values and
// the same gradients for the parameters and x_tail, in either compute dtype; head.detach() keeps the
// head columns of the first weight out of the backward pass.
TEST_P(MlpHead, ForwardWithHeadIsForwardOfTheConcatenation) {
  const auto [dtype, layer_norm] = GetParam();
  // bfloat16: both sides round to 8 significant bits, at different points
  const double tol = dtype == torch::kFloat32 ? 1e-5 : 0.03;
  torch::manual_seed(11);
  const std::vector<int64_t> hidden{32, 16};
  Mlp whole(10, hidden, 3, MlpActivation::kTanh, layer_norm), split(10, hidden, 3, MlpActivation::kTanh, layer_norm);
  soft_update(*split, *whole, 1.0);
  whole->set_compute_dtype(dtype);
  split->set_compute_dtype(dtype);
  const torch::Tensor x_head = torch::randn({24, 8});
  const torch::Tensor tail_w = torch::randn({24, 2}).requires_grad_(true);
  const torch::Tensor tail_s = tail_w.detach().clone().requires_grad_(true);
  const torch::Tensor y_w = whole->forward(torch::cat({x_head, tail_w}, -1));
  const torch::Tensor head = split->head_product(x_head);
  EXPECT_EQ(head.scalar_type(), dtype);
  EXPECT_EQ(head.sizes(), (std::vector<int64_t>{24, 32}));
  const torch::Tensor y_s = split->forward_with_head(head, tail_s);
  EXPECT_EQ(y_s.scalar_type(), torch::kFloat32);
  EXPECT_LT(((y_s - y_w).norm() / y_w.norm()).item<double>(), tol);
  const torch::Tensor r = torch::randn({24, 3});
  (y_w * r).sum().backward();
  (y_s * r).sum().backward();
  const auto pw = whole->named_parameters(), ps = split->named_parameters();
  for (const auto& item : pw) {
    const torch::Tensor& gw = item.value().grad();
    const torch::Tensor& gs = ps[item.key()].grad();
    ASSERT_TRUE(gs.defined()) << item.key();
    EXPECT_EQ(gs.scalar_type(), torch::kFloat32);
    EXPECT_LT(((gs - gw).norm() / gw.norm()).item<double>(), tol) << item.key();
  }
  ASSERT_TRUE(tail_s.grad().defined());
  EXPECT_LT(((tail_s.grad() - tail_w.grad()).norm() / tail_w.grad().norm()).item<double>(), tol);

  // a detached head: gradients reach the tail columns, the bias and the later layers only
  split->zero_grad();
  const torch::Tensor tail_d = tail_w.detach().clone().requires_grad_(true);
  (split->forward_with_head(split->head_product(x_head).detach(), tail_d) * r).sum().backward();
  const torch::Tensor g0 = ps["fc0.weight"].grad();
  ASSERT_TRUE(g0.defined());
  EXPECT_EQ(g0.narrow(1, 0, 8).abs().max().item<double>(), 0.0);
  const torch::Tensor g0_whole_tail = pw["fc0.weight"].grad().narrow(1, 8, 2);
  EXPECT_LT(((g0.narrow(1, 8, 2) - g0_whole_tail).norm() / g0_whole_tail.norm()).item<double>(), tol);
  EXPECT_LT(((tail_d.grad() - tail_w.grad()).norm() / tail_w.grad().norm()).item<double>(), tol);

  // shapes it cannot take
  EXPECT_THROW(split->head_product(torch::randn({4, 10})), std::invalid_argument);  // no tail left
  EXPECT_THROW(split->head_product(torch::randn({8})), std::invalid_argument);
  EXPECT_THROW(split->forward_with_head(head, torch::randn({24, 3})), std::invalid_argument);  // head 8 + tail 3 != 10
  EXPECT_THROW(split->forward_with_head(head, torch::randn({5, 2})), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(ComputeDtypes, MlpHead,
                         ::testing::Combine(::testing::Values(torch::kFloat32, torch::kBFloat16), ::testing::Bool()),
                         [](const ::testing::TestParamInfo<std::tuple<torch::ScalarType, bool>>& info) {
                           return std::string(std::get<0>(info.param) == torch::kFloat32 ? "float32" : "bfloat16") +
                                  (std::get<1>(info.param) ? "_layer_norm" : "");
                         });

TEST(ModelFreeUtil, GradientsFiniteFindsAnyNonFiniteElement) {
  auto a = torch::zeros({3, 4}, torch::requires_grad()), b = torch::zeros({5}, torch::requires_grad());
  const auto undefined_grad = torch::zeros({2}, torch::requires_grad());
  EXPECT_TRUE(gradients_finite({a, b, undefined_grad}));  // no gradient yet
  // largest finite floats: their float32 sum would overflow, the check must still call them finite
  a.mutable_grad() = torch::full({3, 4}, std::numeric_limits<float>::max());
  b.mutable_grad() = torch::ones({5});
  EXPECT_TRUE(gradients_finite({a, b, undefined_grad}));
  for (float bad : {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::quiet_NaN()}) {
    b.mutable_grad() = torch::ones({5});
    b.mutable_grad()[3] = bad;
    EXPECT_FALSE(gradients_finite({a, b})) << bad;
    EXPECT_TRUE(gradients_finite({a})) << bad;
  }
  // +inf and -inf in one gradient sum to NaN: still non-finite
  a.mutable_grad()[0][0] = std::numeric_limits<float>::infinity();
  a.mutable_grad()[1][0] = -std::numeric_limits<float>::infinity();
  EXPECT_FALSE(gradients_finite({a}));
  // gradients that are not contiguous float32 take the general path
  auto d = torch::zeros({4}, torch::TensorOptions().dtype(torch::kFloat64).requires_grad(true));
  d.mutable_grad() = torch::ones({4}, torch::kFloat64);
  EXPECT_TRUE(gradients_finite({d}));
  d.mutable_grad()[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(gradients_finite({d}));
  auto t = torch::zeros({3, 5}, torch::requires_grad());
  t.mutable_grad() = torch::ones({5, 3}).t();  // a transposed view
  ASSERT_FALSE(t.grad().is_contiguous());
  EXPECT_TRUE(gradients_finite({t}));
  t.mutable_grad()[1][4] = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(gradients_finite({t}));
}

TEST(ModelFreeUtil, SeededGeneratorIsolatesDefaultGenerator) {
  torch::manual_seed(42);
  const auto expected = torch::rand({3});
  torch::manual_seed(42);
  torch::Tensor inside_a, inside_b;
  with_seeded_default_generator(7, [&] { inside_a = torch::rand({3}); });
  with_seeded_default_generator(7, [&] { inside_b = torch::rand({3}); });
  EXPECT_TRUE(torch::equal(inside_a, inside_b));
  // the default generator continues as if nothing had happened
  EXPECT_TRUE(torch::equal(torch::rand({3}), expected));
}

}  // namespace
}  // namespace lidarad::model
