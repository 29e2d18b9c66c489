#include "model/process_settings.h"

#include <stdexcept>

#include <torch/torch.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "core/blas_threads.h"
#include "model/wm_nn.h"

namespace lidarad::model {

void apply_process_settings(const ProcessSettings& s) {
  if (s.threads < 1) throw std::invalid_argument("threads must be >= 1");
  if (s.blas_threads < 0) throw std::invalid_argument("blas_threads must be >= 0");
  torch::set_num_threads(s.threads);
  // OpenBLAS's idle threads spin (sched_yield): sized like LibTorch's pool they took half the
  // CPU of a SAC run here
  set_openblas_threads(s.blas_threads > 0 ? s.blas_threads : wm::dnnl_linear() ? 1 : s.threads);
  at::globalContext().setFlushDenormal(s.flush_denormal);
#ifdef __GLIBC__
  if (s.tune_malloc) {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  }
#endif
}

}  // namespace lidarad::model
