#include "model/saliency.h"

namespace lidarad::model {

std::vector<float> action_saliency(const torch::Tensor& action, const torch::Tensor& x) {
  auto sq = torch::zeros_like(x).detach();
  for (int64_t k = 0; k < action.size(1); ++k) {
    // one component at a time: the gradient of a sum over components would let them cancel
    const auto g = torch::autograd::grad({action.select(1, k).sum()}, {x}, {}, /*retain_graph=*/true,
                                         /*create_graph=*/false, /*allow_unused=*/true)[0];
    if (g.defined()) sq = sq + g.detach() * g.detach();
  }
  const auto s = sq.sqrt().to(torch::kCPU, torch::kFloat32).reshape({-1}).contiguous();
  return std::vector<float>(s.data_ptr<float>(), s.data_ptr<float>() + s.numel());
}

}  // namespace lidarad::model
