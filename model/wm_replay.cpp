#include "model/wm_replay.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "model/checkpoint.h"

namespace lidarad::model::wm {

SequenceReplay::SequenceReplay(const ReplayOptions& options) : options_(options), rng_(options.seed) {
  if (options.capacity <= 0 || options.obs_dim <= 0 || options.action_dim <= 0) {
    throw std::invalid_argument("SequenceReplay: capacity, obs_dim and action_dim must be > 0");
  }
  if (options.latent_deter < 0 || options.latent_stoch < 0 || options.online_window < 0 ||
      (options.latent_stoch > 0 && (options.latent_classes < 2 || options.latent_classes > 256))) {
    throw std::invalid_argument("SequenceReplay: latent sizes and online_window must be >= 0, latent_classes in [2, 256]");
  }
  if (!(options.terminal_share >= 0.0 && options.terminal_share < 1.0)) {
    throw std::invalid_argument("SequenceReplay: terminal_share must be in [0, 1), got " +
                                std::to_string(options.terminal_share));
  }
}

int64_t SequenceReplay::physical(int64_t logical) const { return (head_ + logical) % options_.capacity; }

void SequenceReplay::add(const ReplayStep& s) {
  const auto od = options_.obs_dim, ad = options_.action_dim;
  if (static_cast<int64_t>(s.obs.size()) != od || static_cast<int64_t>(s.action.size()) != ad ||
      static_cast<int64_t>(s.residual.size()) != ad) {
    throw std::invalid_argument("SequenceReplay::add: expected obs of " + std::to_string(od) + " and action/residual of " +
                                std::to_string(ad) + " values, got " + std::to_string(s.obs.size()) + "/" +
                                std::to_string(s.action.size()) + "/" + std::to_string(s.residual.size()));
  }
  const auto ld = options_.latent_deter, ls = options_.latent_stoch;
  const bool has_latent = !s.deter.empty() || !s.stoch.empty();
  if (has_latent && (static_cast<int64_t>(s.deter.size()) != ld || static_cast<int64_t>(s.stoch.size()) != ls)) {
    throw std::invalid_argument("SequenceReplay::add: expected a latent of " + std::to_string(ld) + " + " +
                                std::to_string(ls) + " values, got " + std::to_string(s.deter.size()) + " + " +
                                std::to_string(s.stoch.size()));
  }
  int64_t slot;
  if (size_ < options_.capacity) {
    // grow lazily up to the capacity
    slot = size_;
    obs_.insert(obs_.end(), s.obs.begin(), s.obs.end());
    action_.insert(action_.end(), s.action.begin(), s.action.end());
    residual_.insert(residual_.end(), s.residual.begin(), s.residual.end());
    reward_.push_back(s.reward);
    first_.push_back(s.is_first);
    last_.push_back(s.is_last);
    terminal_.push_back(s.is_terminal);
    deter_.resize(deter_.size() + static_cast<size_t>(ld), 0.0f);
    stoch_.resize(stoch_.size() + static_cast<size_t>(ls), 0);
    latent_valid_.push_back(0);
    ++size_;
  } else {
    // overwrite the oldest step
    slot = head_;
    head_ = (head_ + 1) % options_.capacity;
    std::copy(s.obs.begin(), s.obs.end(), obs_.begin() + slot * od);
    std::copy(s.action.begin(), s.action.end(), action_.begin() + slot * ad);
    std::copy(s.residual.begin(), s.residual.end(), residual_.begin() + slot * ad);
    reward_[slot] = s.reward;
    first_[slot] = s.is_first;
    last_[slot] = s.is_last;
    terminal_[slot] = s.is_terminal;
  }
  if (has_latent) {
    std::copy(s.deter.begin(), s.deter.end(), deter_.begin() + slot * ld);
    std::copy(s.stoch.begin(), s.stoch.end(), stoch_.begin() + slot * ls);
  } else {
    std::fill_n(deter_.begin() + slot * ld, ld, 0.0f);
    std::fill_n(stoch_.begin() + slot * ls, ls, uint8_t{0});
  }
  latent_valid_[slot] = has_latent ? 1 : 0;
  // the step now at `slot` replaced the oldest one: drop its terminal id if it had one
  const int64_t oldest_kept = total_added_ + 1 - size_;
  while (!terminal_ids_.empty() && terminal_ids_.front() < oldest_kept) terminal_ids_.pop_front();
  if (s.is_terminal) terminal_ids_.push_back(total_added_);
  ++total_added_;
  // DreamerV3's online queue: consecutive, non-overlapping windows of the newest steps
  const int64_t w = options_.online_window;
  if (w > 0 && total_added_ % w == 0) online_queue_.push_back(total_added_ - w);
}

ReplayBatch SequenceReplay::sample(int64_t batch, int64_t length, const torch::Device& device, int64_t context) {
  if (batch <= 0 || length <= 0) throw std::invalid_argument("SequenceReplay::sample: batch and length must be > 0");
  if (context < 0 || context > 1) throw std::invalid_argument("SequenceReplay::sample: context must be 0 or 1");
  const int64_t span = length + context;
  if (!can_sample(span)) {
    throw std::invalid_argument("SequenceReplay::sample: " + std::to_string(size_) + " steps stored, need " +
                                std::to_string(span));
  }
  const auto od = options_.obs_dim, ad = options_.action_dim;
  const auto ld = options_.latent_deter, ls = options_.latent_stoch, lc = options_.latent_classes;
  auto obs = torch::empty({batch, length, od});
  auto act = torch::empty({batch, length, ad});
  auto res = torch::empty({batch, length, ad});
  auto rew = torch::empty({batch, length});
  auto fir = torch::empty({batch, length});
  auto las = torch::empty({batch, length});
  auto ter = torch::empty({batch, length});
  auto slots = torch::empty({batch, length}, torch::kInt64);
  auto drawn = torch::zeros({batch});
  float* po = obs.data_ptr<float>();
  float* pa = act.data_ptr<float>();
  float* pr = res.data_ptr<float>();
  float* pw = rew.data_ptr<float>();
  float* pf = fir.data_ptr<float>();
  float* pl = las.data_ptr<float>();
  float* pt = ter.data_ptr<float>();
  int64_t* ps = slots.data_ptr<int64_t>();
  torch::Tensor start_deter, start_stoch, start_valid, prev_act, prev_res;
  if (context > 0) {
    start_valid = torch::zeros({batch});
    start_deter = torch::zeros({batch, ld});
    start_stoch = torch::zeros({batch, ls, std::max<int64_t>(lc, 1)});
    prev_act = torch::empty({batch, ad});
    prev_res = torch::empty({batch, ad});
  }
  // logical index of the oldest step in the buffer, counted in steps ever added
  const int64_t oldest = total_added_ - size_;
  std::uniform_int_distribution<int64_t> start_dist(0, size_ - span);
  // terminal windows: the terminal ids whose window [id - span + 1, id] lies inside the buffer
  // (terminal_ids_ is sorted, so they are a suffix of it)
  const auto first_eligible = std::lower_bound(terminal_ids_.begin(), terminal_ids_.end(), oldest + span - 1);
  const int64_t eligible = terminal_ids_.end() - first_eligible;
  int64_t terminal_rows = eligible > 0 ? std::llround(options_.terminal_share * static_cast<double>(batch)) : 0;
  for (int64_t b = 0; b < batch; ++b) {
    int64_t start = -1;
    while (start < 0 && !online_queue_.empty()) {
      const int64_t logical = online_queue_.front() - oldest;
      online_queue_.pop_front();
      // a queued window needs `span` stored steps from its start (the agent queues exactly
      // length + context); one that was overwritten meanwhile is dropped
      if (logical >= 0 && logical + span <= size_) start = logical;
    }
    if (start < 0 && terminal_rows > 0) {
      --terminal_rows;
      const int64_t pick = std::uniform_int_distribution<int64_t>(0, eligible - 1)(rng_);
      start = *(first_eligible + pick) - oldest - span + 1;
      drawn.data_ptr<float>()[b] = 1.0f;
    }
    if (start < 0) start = start_dist(rng_);
    if (context > 0) {
      const int64_t src = physical(start);
      std::memcpy(prev_act.data_ptr<float>() + b * ad, action_.data() + src * ad, sizeof(float) * ad);
      std::memcpy(prev_res.data_ptr<float>() + b * ad, residual_.data() + src * ad, sizeof(float) * ad);
      if (latent_valid_[src]) {
        start_valid.data_ptr<float>()[b] = 1.0f;
        std::memcpy(start_deter.data_ptr<float>() + b * ld, deter_.data() + src * ld, sizeof(float) * ld);
        float* pz = start_stoch.data_ptr<float>() + b * ls * lc;
        for (int64_t k = 0; k < ls; ++k) pz[k * lc + stoch_[src * ls + k]] = 1.0f;
      }
    }
    for (int64_t t = 0; t < length; ++t) {
      const int64_t src = physical(start + context + t);
      const int64_t dst = b * length + t;
      std::memcpy(po + dst * od, obs_.data() + src * od, sizeof(float) * od);
      std::memcpy(pa + dst * ad, action_.data() + src * ad, sizeof(float) * ad);
      std::memcpy(pr + dst * ad, residual_.data() + src * ad, sizeof(float) * ad);
      pw[dst] = reward_[src];
      pf[dst] = first_[src];
      pl[dst] = last_[src];
      pt[dst] = terminal_[src];
      ps[dst] = src;
    }
  }
  ReplayBatch out;
  out.obs = obs.to(device);
  out.action = act.to(device);
  out.residual = res.to(device);
  out.reward = rew.to(device);
  out.is_first = fir.to(device);
  out.is_last = las.to(device);
  out.is_terminal = ter.to(device);
  if (context > 0) {
    out.start_deter = start_deter.to(device);
    out.start_stoch = start_stoch.to(device);
    out.start_valid = start_valid.to(device);
    out.prev_action = prev_act.to(device);
    out.prev_residual = prev_res.to(device);
  }
  out.slot = slots;
  out.terminal_drawn = drawn.to(device);
  return out;
}

void SequenceReplay::update_latents(const torch::Tensor& slot, const torch::Tensor& deter, const torch::Tensor& stoch) {
  const auto ld = options_.latent_deter, ls = options_.latent_stoch;
  if (ld == 0 && ls == 0) return;
  const auto n = slot.numel();
  const auto d = deter.detach().to(torch::kCPU, torch::kFloat32).reshape({n, ld}).contiguous();
  const auto z = stoch.detach().to(torch::kCPU).reshape({n, ls, -1}).argmax(-1).to(torch::kUInt8).contiguous();
  const auto sl = slot.to(torch::kCPU, torch::kInt64).reshape({n}).contiguous();
  const float* pd = d.data_ptr<float>();
  const uint8_t* pz = z.data_ptr<uint8_t>();
  const int64_t* ps = sl.data_ptr<int64_t>();
  for (int64_t i = 0; i < n; ++i) {
    const int64_t s = ps[i];
    if (s < 0 || s >= size_) throw std::invalid_argument("SequenceReplay::update_latents: slot out of range");
    std::memcpy(deter_.data() + s * ld, pd + i * ld, sizeof(float) * ld);
    std::memcpy(stoch_.data() + s * ls, pz + i * ls, ls);
    latent_valid_[s] = 1;
  }
}

namespace {
template <typename T>
torch::Tensor to_tensor(const std::vector<T>& v, torch::ScalarType type) {
  auto t = torch::empty({static_cast<int64_t>(v.size())}, type);
  if (!v.empty()) std::memcpy(t.data_ptr(), v.data(), sizeof(T) * v.size());
  return t;
}
template <typename T>
void from_tensor(const torch::Tensor& t, std::vector<T>* v) {
  auto c = t.contiguous();
  v->resize(static_cast<size_t>(c.numel()));
  if (!v->empty()) std::memcpy(v->data(), c.data_ptr(), sizeof(T) * v->size());
}
}  // namespace

void SequenceReplay::save(torch::serialize::OutputArchive& a, const std::string& p) const {
  a.write(p + "obs", to_tensor(obs_, torch::kFloat32));
  a.write(p + "action", to_tensor(action_, torch::kFloat32));
  a.write(p + "residual", to_tensor(residual_, torch::kFloat32));
  a.write(p + "reward", to_tensor(reward_, torch::kFloat32));
  a.write(p + "is_first", to_tensor(first_, torch::kUInt8));
  a.write(p + "is_last", to_tensor(last_, torch::kUInt8));
  a.write(p + "is_terminal", to_tensor(terminal_, torch::kUInt8));
  a.write(p + "latent_deter", to_tensor(deter_, torch::kFloat32));
  a.write(p + "latent_stoch", to_tensor(stoch_, torch::kUInt8));
  a.write(p + "latent_valid", to_tensor(latent_valid_, torch::kUInt8));
  a.write(p + "online_queue", to_tensor(std::vector<int64_t>(online_queue_.begin(), online_queue_.end()), torch::kInt64));
  write_counter(a, p + "size", size_);
  write_counter(a, p + "head", head_);
  write_counter(a, p + "total_added", total_added_);
  write_counter(a, p + "capacity", options_.capacity);
  write_counter(a, p + "obs_dim", options_.obs_dim);
  write_rng(a, p + "rng", rng_);
}

void SequenceReplay::load(torch::serialize::InputArchive& a, const std::string& p) {
  if (read_counter(a, p + "capacity") != options_.capacity || read_counter(a, p + "obs_dim") != options_.obs_dim) {
    throw std::runtime_error("SequenceReplay::load: checkpoint replay has a different capacity or obs_dim");
  }
  auto read = [&a, &p](const std::string& key) {
    torch::Tensor x;  // fresh per key: read() assigns into a defined tensor in place
    a.read(p + key, x);
    return x;
  };
  from_tensor(read("obs"), &obs_);
  from_tensor(read("action"), &action_);
  from_tensor(read("residual"), &residual_);
  from_tensor(read("reward"), &reward_);
  from_tensor(read("is_first"), &first_);
  from_tensor(read("is_last"), &last_);
  from_tensor(read("is_terminal"), &terminal_);
  from_tensor(read("latent_deter"), &deter_);
  from_tensor(read("latent_stoch"), &stoch_);
  from_tensor(read("latent_valid"), &latent_valid_);
  std::vector<int64_t> queue;
  from_tensor(read("online_queue"), &queue);
  online_queue_.assign(queue.begin(), queue.end());
  size_ = read_counter(a, p + "size");
  head_ = read_counter(a, p + "head");
  total_added_ = read_counter(a, p + "total_added");
  read_rng(a, p + "rng", &rng_);
  if (static_cast<int64_t>(reward_.size()) != size_ || static_cast<int64_t>(obs_.size()) != size_ * options_.obs_dim ||
      static_cast<int64_t>(latent_valid_.size()) != size_ || static_cast<int64_t>(terminal_.size()) != size_ ||
      static_cast<int64_t>(deter_.size()) != size_ * options_.latent_deter ||
      static_cast<int64_t>(stoch_.size()) != size_ * options_.latent_stoch) {
    throw std::runtime_error("SequenceReplay::load: corrupt replay (sizes disagree)");
  }
  index_terminals();
}

void SequenceReplay::index_terminals() {
  terminal_ids_.clear();
  const int64_t oldest = total_added_ - size_;
  for (int64_t i = 0; i < size_; ++i) {
    if (terminal_[physical(i)]) terminal_ids_.push_back(oldest + i);
  }
}

}  // namespace lidarad::model::wm
