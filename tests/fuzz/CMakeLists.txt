# libFuzzer targets (clang, -DMCNR_FUZZ=ON; tools/ci-sanitize.sh runs each for a fixed number
# of inputs from the seed corpora in corpus/<target>/). The libraries are built with
# -fsanitize=fuzzer-no-link plus ASan and UBSan (the top-level CMakeLists.txt); only these
# executables link libFuzzer's main.
foreach(target fuzz_scene fuzz_obj fuzz_exr)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mcnr_tools)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
