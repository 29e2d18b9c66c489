#include "model/wm_replay.h"

#include <cstring>
#include <stdexcept>

#include "model/checkpoint.h"

namespace lidarad::model::wm {

SequenceReplay::SequenceReplay(const ReplayOptions& options) : options_(options), rng_(options.seed) {
  if (options.capacity <= 0 || options.obs_dim <= 0 || options.action_dim <= 0) {
    throw std::invalid_argument("SequenceReplay: capacity, obs_dim and action_dim must be > 0");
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
  ++total_added_;
}

ReplayBatch SequenceReplay::sample(int64_t batch, int64_t length, const torch::Device& device) {
  if (batch <= 0 || length <= 0) throw std::invalid_argument("SequenceReplay::sample: batch and length must be > 0");
  if (!can_sample(length)) {
    throw std::invalid_argument("SequenceReplay::sample: " + std::to_string(size_) + " steps stored, need " +
                                std::to_string(length));
  }
  const auto od = options_.obs_dim, ad = options_.action_dim;
  auto obs = torch::empty({batch, length, od});
  auto act = torch::empty({batch, length, ad});
  auto res = torch::empty({batch, length, ad});
  auto rew = torch::empty({batch, length});
  auto fir = torch::empty({batch, length});
  auto las = torch::empty({batch, length});
  auto ter = torch::empty({batch, length});
  float* po = obs.data_ptr<float>();
  float* pa = act.data_ptr<float>();
  float* pr = res.data_ptr<float>();
  float* pw = rew.data_ptr<float>();
  float* pf = fir.data_ptr<float>();
  float* pl = las.data_ptr<float>();
  float* pt = ter.data_ptr<float>();
  std::uniform_int_distribution<int64_t> start_dist(0, size_ - length);
  for (int64_t b = 0; b < batch; ++b) {
    const int64_t start = start_dist(rng_);
    for (int64_t t = 0; t < length; ++t) {
      const int64_t src = physical(start + t);
      const int64_t dst = b * length + t;
      std::memcpy(po + dst * od, obs_.data() + src * od, sizeof(float) * od);
      std::memcpy(pa + dst * ad, action_.data() + src * ad, sizeof(float) * ad);
      std::memcpy(pr + dst * ad, residual_.data() + src * ad, sizeof(float) * ad);
      pw[dst] = reward_[src];
      pf[dst] = first_[src];
      pl[dst] = last_[src];
      pt[dst] = terminal_[src];
    }
  }
  return {obs.to(device), act.to(device), res.to(device), rew.to(device), fir.to(device), las.to(device), ter.to(device)};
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
  size_ = read_counter(a, p + "size");
  head_ = read_counter(a, p + "head");
  total_added_ = read_counter(a, p + "total_added");
  read_rng(a, p + "rng", &rng_);
  if (static_cast<int64_t>(reward_.size()) != size_ || static_cast<int64_t>(obs_.size()) != size_ * options_.obs_dim) {
    throw std::runtime_error("SequenceReplay::load: corrupt replay (sizes disagree)");
  }
}

}  // namespace lidarad::model::wm
