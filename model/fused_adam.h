#pragma once
// One torch::optim::Adam step in a single pass over each parameter (model/fused_adam.cpp: why).

#include <torch/torch.h>

namespace lidarad::model {

/// Applies one step of `optimizer` to its parameters: the update of torch::optim::Adam::step()
/// (LibTorch 1.13: m = β1 m + (1 − β1) g, v = β2 v + (1 − β2) g², p −= lr / (1 − β1^t) · m /
/// (√v / √(1 − β2^t) + ε)), computed in one pass over each float32 parameter instead of Adam's
/// eight tensor operations and two temporaries. It reads and writes the optimiser's own state
/// (step count, exp_avg, exp_avg_sq; created as Adam creates it), so optimizer.step(),
/// checkpoints and this function can be mixed freely. Parameters without a gradient are skipped,
/// as Adam skips them. When any group has amsgrad or weight decay, or any parameter with a
/// gradient is not a contiguous float32 CPU tensor, the whole step is optimizer.step(). Results agree with optimizer.step() to float32 rounding (the order of operations is
/// Adam's; fused multiply-adds may differ).
void fused_adam_step(torch::optim::Adam& optimizer);

}  // namespace lidarad::model
