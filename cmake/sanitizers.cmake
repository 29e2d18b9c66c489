# Sanitizer and fuzzing builds (docs/safety.md). Each wants a build folder of its own:
#   cmake -S . -B build-asan -DLIDARAD_SANITIZE=ON              (gcc or clang: the unit tests)
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DLIDARAD_FUZZ=ON   (harnesses; also the tests)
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
  # The Python module is loaded by an uninstrumented interpreter, which gets the ASan runtime by
  # LD_PRELOAD (python/CMakeLists.txt). gcc links that shared runtime into every program anyway;
  # clang links a static copy by default, and a program with its own copy refuses to start under
  # the preload (the Python tests run `lidarad`), so with clang every program takes the shared one.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                    OUTPUT_VARIABLE LIDARAD_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
    get_filename_component(LIDARAD_ASAN_RUNTIME_DIR ${LIDARAD_ASAN_RUNTIME} DIRECTORY)
    add_link_options(-shared-libasan -Wl,-rpath,${LIDARAD_ASAN_RUNTIME_DIR})
  else()
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE LIDARAD_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
endif()

# Per-test time limit of ctest (seconds): the learning tests (a world model trained for minutes;
# Train.DreamerV3LearnsToDriveOnStraightRoad ran past 900 s on a 2-core AMD EPYC in session 7)
# run several times slower instrumented (docs/safety.md, "Sanitizer build").
if(LIDARAD_SANITIZE)
  set(LIDARAD_TEST_TIMEOUT 3600)
else()
  set(LIDARAD_TEST_TIMEOUT 1800)
endif()
