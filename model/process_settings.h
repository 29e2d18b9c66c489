// Settings that belong to the whole process, not to one agent: thread pools, denormal floats and
// the allocator. `lidarad` applies them once at program start (apps/main.cpp); benchmarks and tests
// that train call apply_process_settings themselves. No agent changes them: each agent draws its
// random numbers from a generator of its own (model_free_util.h, GeneratorScope).
#pragma once

namespace lidarad::model {

struct ProcessSettings {
  /// LibTorch intra-op threads (torch::set_num_threads). The env is single-threaded, and two pools
  /// fighting over 2 cores cost more than they give (docs/training.md), hence 1.
  int threads = 1;
  /// OpenBLAS's own thread pool, which torch::set_num_threads does not reach; 0 = as `threads`,
  /// except 1 while the world models' large products run on oneDNN (wm::dnnl_linear()), where
  /// OpenBLAS only serves small products (docs/world-model.md, "Threads and speed").
  int blas_threads = 0;
  /// Flush denormal floats to zero: tiny gradients and probabilities otherwise slow CPU updates
  /// down several-fold.
  bool flush_denormal = true;
  /// glibc only: keep freed memory in the heap (mallopt M_MMAP_THRESHOLD / M_TRIM_THRESHOLD 1 GiB)
  /// so the large per-update temporaries are not page-faulted afresh on every update (measured
  /// 2.5x on the world models' actor-critic phase); the heap keeps its peak.
  bool tune_malloc = true;
};

/// Applies `settings` to this process. Throws std::invalid_argument for threads < 1 or
/// blas_threads < 0.
void apply_process_settings(const ProcessSettings& settings);

}  // namespace lidarad::model
