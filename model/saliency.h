// Policy saliency (model/agent.h, ActDiagnosis::saliency): how much a decision depends on each
// observation entry.
#pragma once

#include <vector>

#include <torch/torch.h>

namespace lidarad::model {

/// sqrt(sum_k (d action_k / d x_i)^2) for every entry i of `x` ([1, obs_dim], requires_grad), where
/// `action` ([1, A]) was computed from `x` with gradients on; [obs_dim] as float32. Uses
/// torch::autograd::grad, so no parameter's .grad is touched. An entry the action does not depend
/// on gets 0.
std::vector<float> action_saliency(const torch::Tensor& action, const torch::Tensor& x);

}  // namespace lidarad::model
