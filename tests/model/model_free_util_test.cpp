// Tests model/model_free_util.cpp: running statistics, Polyak updates, device parsing, YAML key checks.
#include "model/model_free_util.h"

#include <gtest/gtest.h>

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
