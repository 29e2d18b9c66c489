# Sanitizer and fuzzing builds (docs/safety.md). Each wants a build folder of its own:
#   cmake -S . -B build-asan -DLIDARAD_SANITIZE=ON              (gcc or clang: the unit tests)
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DLIDARAD_FUZZ=ON -DLIDARAD_BUILD_MODEL=OFF
option(LIDARAD_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LIDARAD_FUZZ "Build the libFuzzer harnesses under fuzz/ (clang only; implies LIDARAD_SANITIZE)" OFF)

if(LIDARAD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LIDARAD_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(LIDARAD_SANITIZE ON)
  # coverage feedback for libFuzzer in every library; the harnesses link the fuzzer's main
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(LIDARAD_SANITIZE)
  # undefined behaviour aborts (a finding, not a log line); frame pointers for readable stacks
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
