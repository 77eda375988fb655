# CMake generated Testfile for 
# Source directory: /work/wt/denoise/tests
# Build directory: /work/wt/denoise/build-asan/tests
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
include("/work/wt/denoise/build-asan/tests/mcnr_tests_include-b12d07c.cmake")
add_test([=[cli_bad_input]=] "bash" "/work/wt/denoise/tests/cli_bad_input.sh" "/work/wt/denoise/build-asan/mcnr" "/work/wt/denoise")
set_tests_properties([=[cli_bad_input]=] PROPERTIES  _BACKTRACE_TRIPLES "/work/wt/denoise/tests/CMakeLists.txt;27;add_test;/work/wt/denoise/tests/CMakeLists.txt;0;")
