// Sizing OpenBLAS's own thread pool, which torch::set_num_threads does not reach.
#pragma once

#include <dlfcn.h>

namespace lidarad {

/// Calls openblas_set_num_threads(threads) when an OpenBLAS is loaded in this process (looked up
/// with dlsym, so a build against another BLAS still links and runs). Returns whether it was found.
inline bool set_openblas_threads(int threads) {
  using SetThreads = void (*)(int);
  auto* set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set == nullptr) return false;
  set(threads);
  return true;
}

}  // namespace lidarad
