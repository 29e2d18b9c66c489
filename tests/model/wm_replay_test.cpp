// Tests model/wm_replay.cpp: windows of consecutive steps, ring overwrite, seeding, save/load.
#include "model/wm_replay.h"

#include <algorithm>
#include <set>
#include <sstream>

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

// saves `from` to an in-memory archive and loads it into `to` (which throws what load() throws)
void save_and_load(const SequenceReplay& from, SequenceReplay* to) {
  torch::serialize::OutputArchive out;
  from.save(out, "r/");
  std::stringstream buf;
  out.save_to(buf);
  torch::serialize::InputArchive in;
  in.load_from(buf);
  to->load(in, "r/");
}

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

// a replay whose steps carry a latent: deter = [id, 2 id], z = class (id mod 3) for both latents
ReplayOptions latent_opts(int64_t cap, int64_t online_window = 0) {
  ReplayOptions o = opts(cap);
  o.latent_deter = 2;
  o.latent_stoch = 2;
  o.latent_classes = 3;
  o.online_window = online_window;
  return o;
}

ReplayStep latent_step(float id, bool first = false) {
  ReplayStep s = step(id, first);
  s.deter = {id, 2 * id};
  const auto c = static_cast<uint8_t>(static_cast<int>(id) % 3);
  s.stoch = {c, c};
  return s;
}

TEST(WmReplay, OnlineQueueServesTheNewestWindowsFirstInOrder) {
  SequenceReplay r(latent_opts(100, 4));
  for (int i = 0; i < 12; ++i) r.add(latent_step(static_cast<float>(i)));
  EXPECT_EQ(r.online_pending(), 3);  // windows starting at steps 0, 4, 8
  const auto a = r.sample(2, 4, torch::kCPU);
  EXPECT_FLOAT_EQ(a.reward[0][0].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(a.reward[1][0].item<float>(), 4.0f);
  EXPECT_EQ(r.online_pending(), 1);
  const auto b = r.sample(1, 4, torch::kCPU);
  EXPECT_FLOAT_EQ(b.reward[0][0].item<float>(), 8.0f);
  EXPECT_EQ(r.online_pending(), 0);
  for (int i = 12; i < 16; ++i) r.add(latent_step(static_cast<float>(i)));
  EXPECT_EQ(r.online_pending(), 1);
  EXPECT_FLOAT_EQ(r.sample(1, 4, torch::kCPU).reward[0][0].item<float>(), 12.0f);
  // without the queue the first window is a uniform draw, not the newest data
  SequenceReplay u(latent_opts(100, 0));
  for (int i = 0; i < 12; ++i) u.add(latent_step(static_cast<float>(i)));
  EXPECT_EQ(u.online_pending(), 0);
}

TEST(WmReplay, QueuedWindowsThatWereOverwrittenAreDropped) {
  SequenceReplay r(latent_opts(6, 3));
  for (int i = 0; i < 9; ++i) r.add(latent_step(static_cast<float>(i)));  // windows 0, 3, 6; step 0-2 gone
  const auto b = r.sample(1, 3, torch::kCPU);
  EXPECT_FLOAT_EQ(b.reward[0][0].item<float>(), 3.0f);
  EXPECT_EQ(r.online_pending(), 1);
}

TEST(WmReplay, ContextGivesTheStoredLatentAndTheTruePreviousAction) {
  SequenceReplay r(latent_opts(100));
  r.add(step(0.0f, true));  // no latent stored for step 0
  for (int i = 1; i < 30; ++i) r.add(latent_step(static_cast<float>(i)));
  const auto b = r.sample(16, 5, torch::kCPU, 1);
  ASSERT_TRUE(b.start_deter.defined());
  EXPECT_EQ(b.start_stoch.sizes(), torch::IntArrayRef({16, 2, 3}));
  for (int i = 0; i < 16; ++i) {
    const float first = b.reward[i][0].item<float>();  // id of the window's first step
    const float ctx = first - 1;                       // the context step before it
    ASSERT_GE(ctx, 0.0f);
    EXPECT_FLOAT_EQ(b.prev_action[i][0].item<float>(), 10 * ctx);
    const bool stored = ctx > 0;
    EXPECT_FLOAT_EQ(b.start_valid[i].item<float>(), stored ? 1.0f : 0.0f);
    EXPECT_FLOAT_EQ(b.start_deter[i][1].item<float>(), stored ? 2 * ctx : 0.0f);
    if (stored) {
      const int c = static_cast<int>(ctx) % 3;
      EXPECT_FLOAT_EQ(b.start_stoch[i][0][c].item<float>(), 1.0f);
      EXPECT_FLOAT_EQ(b.start_stoch[i].sum().item<float>(), 2.0f);
    }
    EXPECT_EQ(b.slot[i][0].item<int64_t>(), static_cast<int64_t>(first));
  }
  // update_latents writes posterior latents back to the sampled slots
  const auto deter = torch::full({16, 5, 2}, -7.0f);
  auto stoch = torch::zeros({16, 5, 2, 3});
  stoch.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(), 2}, 1.0f);
  r.update_latents(b.slot, deter, stoch);
  // a window right after a refreshed step now starts from the new latent
  bool checked = false;
  for (int tries = 0; tries < 50 && !checked; ++tries) {
    const auto c = r.sample(1, 2, torch::kCPU, 1);
    const int64_t ctx_slot = c.slot[0][0].item<int64_t>() - 1;
    const bool refreshed = (b.slot == ctx_slot).any().item<bool>();
    if (!refreshed) continue;
    EXPECT_FLOAT_EQ(c.start_deter[0][0].item<float>(), -7.0f);
    EXPECT_FLOAT_EQ(c.start_stoch[0][1][2].item<float>(), 1.0f);
    EXPECT_FLOAT_EQ(c.start_valid[0].item<float>(), 1.0f);
    checked = true;
  }
  EXPECT_TRUE(checked);
}

TEST(WmReplay, LatentsAndQueueSurviveSaveAndLoad) {
  SequenceReplay a(latent_opts(50, 4));
  for (int i = 0; i < 10; ++i) a.add(latent_step(static_cast<float>(i)));
  SequenceReplay b(latent_opts(50, 4));
  save_and_load(a, &b);
  EXPECT_EQ(b.online_pending(), a.online_pending());
  const auto x = a.sample(3, 3, torch::kCPU, 1), y = b.sample(3, 3, torch::kCPU, 1);
  EXPECT_TRUE(torch::equal(x.start_deter, y.start_deter));
  EXPECT_TRUE(torch::equal(x.reward, y.reward));
}

// a replay of `n` steps whose steps `terminals` end an episode by termination (the next one starts it)
SequenceReplay with_terminals(ReplayOptions o, int n, std::vector<int> terminals) {
  SequenceReplay r(o);
  for (int i = 0; i < n; ++i) {
    const bool term = std::find(terminals.begin(), terminals.end(), i) != terminals.end();
    const bool first = i == 0 || std::find(terminals.begin(), terminals.end(), i - 1) != terminals.end();
    auto s = step(static_cast<float>(i), first);
    s.is_last = term;
    s.is_terminal = term;
    r.add(s);
  }
  return r;
}

TEST(WmReplay, TerminalShareDrawsWindowsEndingOnATerminalStep) {
  ReplayOptions o = opts(200);
  o.terminal_share = 0.25;
  // terminals at 3 (too early for a window of 5 + context 1 before it), 40, 95 and 150
  auto r = with_terminals(o, 160, {3, 40, 95, 150});
  EXPECT_EQ(r.terminal_count(), 4);
  std::set<float> ends;
  for (int draw = 0; draw < 40; ++draw) {
    const auto b = r.sample(8, 5, torch::kCPU, 1);
    // round(0.25 * 8) = 2 rows end on a terminal step, the first rows after the (empty) online queue
    // and are marked as the share's draws; the uniform rows are not
    EXPECT_TRUE(torch::equal(b.terminal_drawn, torch::tensor({1.f, 1.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f})));
    for (int i = 0; i < 2; ++i) {
      EXPECT_FLOAT_EQ(b.is_terminal[i][4].item<float>(), 1.0f);
      EXPECT_FLOAT_EQ(b.reward[i][0].item<float>() + 4, b.reward[i][4].item<float>());  // consecutive steps
      ends.insert(b.reward[i][4].item<float>());
    }
  }
  EXPECT_EQ(ends, (std::set<float>{40.0f, 95.0f, 150.0f}));  // all eligible ones, never step 3
  // share 0 (DreamerV3) draws uniformly: rows rarely end on one of 4 terminals in 160 steps
  auto u = with_terminals(opts(200), 160, {3, 40, 95, 150});
  int ending = 0;
  for (int draw = 0; draw < 40; ++draw) {
    const auto b = u.sample(8, 5, torch::kCPU, 1);
    ending += b.is_terminal.select(1, 4).sum().item<int>();
    EXPECT_FLOAT_EQ(b.terminal_drawn.sum().item<float>(), 0.0f);
  }
  EXPECT_LT(ending, 40);  // expected 320 rows * 3/155 = 6; a share of 0.25 would give 80
}

TEST(WmReplay, TerminalShareForgetsOverwrittenTerminalsAndSurvivesSaveAndLoad) {
  ReplayOptions o = opts(50, 11);
  o.terminal_share = 0.5;
  auto r = with_terminals(o, 120, {20, 60, 100});  // steps 0-69 overwritten: 20 and 60 are gone
  EXPECT_EQ(r.terminal_count(), 1);
  for (int draw = 0; draw < 10; ++draw) {
    const auto b = r.sample(4, 6, torch::kCPU);
    EXPECT_FLOAT_EQ(b.reward[0][5].item<float>(), 100.0f);
    EXPECT_FLOAT_EQ(b.reward[1][5].item<float>(), 100.0f);
  }
  SequenceReplay loaded(o);
  save_and_load(r, &loaded);
  EXPECT_EQ(loaded.terminal_count(), 1);
  EXPECT_TRUE(torch::equal(r.sample(4, 6, torch::kCPU).reward, loaded.sample(4, 6, torch::kCPU).reward));
  // no terminal stored yet: every row is uniform
  auto none = with_terminals(o, 30, {});
  EXPECT_FLOAT_EQ(none.sample(4, 6, torch::kCPU).is_terminal.sum().item<float>(), 0.0f);
  ReplayOptions bad = opts(50);
  bad.terminal_share = 1.0;
  EXPECT_THROW(SequenceReplay{bad}, std::invalid_argument);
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
  save_and_load(a, &b);
  EXPECT_EQ(b.size(), 12);
  EXPECT_EQ(b.total_added(), 17);
  const auto x = a.sample(6, 5, torch::kCPU), y = b.sample(6, 5, torch::kCPU);
  EXPECT_TRUE(torch::equal(x.obs, y.obs));
  EXPECT_TRUE(torch::equal(x.is_first, y.is_first));
  SequenceReplay wrong(opts(13));
  EXPECT_THROW(save_and_load(a, &wrong), std::runtime_error);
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
