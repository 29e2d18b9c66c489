// Tests model/wm_replay.cpp: windows of consecutive steps, ring overwrite, seeding, save/load.
#include "model/wm_replay.h"

#include <gtest/gtest.h>

namespace lidarad::model::wm {
namespace {

ReplayStep step(float id, bool first = false) {
  ReplayStep s;
  s.obs = {id, -id, 0.5f};
  s.action = {id * 10, 1.5f};
  s.residual = {0.1f, -0.1f};
  s.reward = id;
  s.is_first = first;
  s.is_last = false;
  s.is_terminal = false;
  return s;
}

ReplayOptions opts(int64_t cap, uint64_t seed = 7) { return ReplayOptions{cap, 3, 2, seed}; }

TEST(WmReplay, SamplesConsecutiveWindows) {
  SequenceReplay r(opts(100));
  for (int i = 0; i < 30; ++i) r.add(step(static_cast<float>(i), i % 10 == 0));
  ASSERT_TRUE(r.can_sample(8));
  const auto b = r.sample(5, 8, torch::kCPU);
  EXPECT_EQ(b.obs.sizes(), torch::IntArrayRef({5, 8, 3}));
  EXPECT_EQ(b.action.sizes(), torch::IntArrayRef({5, 8, 2}));
  EXPECT_EQ(b.reward.sizes(), torch::IntArrayRef({5, 8}));
  for (int i = 0; i < 5; ++i) {
    const float start = b.reward[i][0].item<float>();
    for (int t = 0; t < 8; ++t) {
      EXPECT_FLOAT_EQ(b.reward[i][t].item<float>(), start + t);
      EXPECT_FLOAT_EQ(b.obs[i][t][1].item<float>(), -(start + t));
      EXPECT_FLOAT_EQ(b.action[i][t][0].item<float>(), 10 * (start + t));  // raw action kept unclipped
      EXPECT_FLOAT_EQ(b.is_first[i][t].item<float>(), static_cast<int>(start + t) % 10 == 0 ? 1.0f : 0.0f);
    }
  }
}

TEST(WmReplay, RingDropsOldestSteps) {
  SequenceReplay r(opts(10));
  for (int i = 0; i < 25; ++i) r.add(step(static_cast<float>(i)));
  EXPECT_EQ(r.size(), 10);
  EXPECT_EQ(r.total_added(), 25);
  const auto b = r.sample(50, 10, torch::kCPU);
  for (int i = 0; i < 50; ++i) {
    for (int t = 0; t < 10; ++t) EXPECT_FLOAT_EQ(b.reward[i][t].item<float>(), 15.0f + t);
  }
}

TEST(WmReplay, SeededSamplerIsDeterministic) {
  SequenceReplay a(opts(100, 3)), b(opts(100, 3)), c(opts(100, 4));
  for (int i = 0; i < 60; ++i) {
    a.add(step(static_cast<float>(i)));
    b.add(step(static_cast<float>(i)));
    c.add(step(static_cast<float>(i)));
  }
  const auto x = a.sample(8, 4, torch::kCPU), y = b.sample(8, 4, torch::kCPU), z = c.sample(8, 4, torch::kCPU);
  EXPECT_TRUE(torch::equal(x.reward, y.reward));
  EXPECT_FALSE(torch::equal(x.reward, z.reward));
}

TEST(WmReplay, SaveLoadRestoresContentsAndSampler) {
  SequenceReplay a(opts(12, 5)), b(opts(12, 99));
  for (int i = 0; i < 17; ++i) a.add(step(static_cast<float>(i), i == 3));
  torch::serialize::OutputArchive out;
  a.save(out, "r/");
  std::stringstream ss;
  out.save_to(ss);
  torch::serialize::InputArchive in;
  in.load_from(ss);
  b.load(in, "r/");
  EXPECT_EQ(b.size(), 12);
  EXPECT_EQ(b.total_added(), 17);
  const auto x = a.sample(6, 5, torch::kCPU), y = b.sample(6, 5, torch::kCPU);
  EXPECT_TRUE(torch::equal(x.obs, y.obs));
  EXPECT_TRUE(torch::equal(x.is_first, y.is_first));
  SequenceReplay wrong(opts(13));
  torch::serialize::InputArchive in2;
  std::stringstream ss2;
  out.save_to(ss2);
  in2.load_from(ss2);
  EXPECT_THROW(wrong.load(in2, "r/"), std::runtime_error);
}

TEST(WmReplay, RejectsWrongSizesAndShortBuffer) {
  SequenceReplay r(opts(10));
  auto s = step(1);
  s.obs.push_back(0);
  EXPECT_THROW(r.add(s), std::invalid_argument);
  r.add(step(1));
  EXPECT_FALSE(r.can_sample(2));
  EXPECT_THROW(r.sample(1, 2, torch::kCPU), std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::model::wm
