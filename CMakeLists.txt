cmake_minimum_required(VERSION 3.25)
# The version mcnr reports (mcnr --version, the EXRs' software attribute): tools/version.h.in.
project(mcnr VERSION 0.1.0 LANGUAGES CXX)

# Only the mcnr executable is needed to render and denoise; the tests need Catch2 and the
# throughput benchmarks the benchmark library (libbenchmark-dev), found only when these are built.
option(MCNR_BUILD_TESTS "Build the tests (needs Catch2 v2)" ON)
option(MCNR_BUILD_BENCHMARKS "Build mcnr_bench and mcnr_bench_denoise (needs libbenchmark-dev)" ON)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_compile_options(-Wall -Wextra)
# sqrt and friends need not set errno: lets the compiler inline them.
add_compile_options(-fno-math-errno)

# AddressSanitizer and UndefinedBehaviorSanitizer, float-to-int casts that overflow included;
# the first error stops the program. The debug-info level is the build type's
# (tools/ci-sanitize.sh asks for line tables only: enough for the reports' stacks).
option(MCNR_SANITIZE "Build with -fsanitize=address,undefined,float-cast-overflow" OFF)
# The same, plus libFuzzer targets (clang only) for the scene parser, the OBJ reader and the EXR
# frame reader: CI's sanitizer tree (tools/ci-sanitize.sh), for the test suite and the fuzzers.
option(MCNR_FUZZ "MCNR_SANITIZE and the libFuzzer targets in tests/fuzz (clang)" OFF)
if(MCNR_SANITIZE OR MCNR_FUZZ)
  set(sanitizers -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                 -fno-omit-frame-pointer)
  if(MCNR_FUZZ)
    list(APPEND sanitizers -fsanitize=fuzzer-no-link)
  endif()
  add_compile_options(${sanitizers})
  add_link_options(${sanitizers})
endif()

# Debian 12 packages only (tools/setup.sh installs them).
find_package(embree 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO config names /usr/include/opencv4 even when OpenCV is not installed;
# mcnr does not use OpenCV, so drop the path rather than install OpenCV.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TinyGLTF REQUIRED)
if(MCNR_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
endif()
if(MCNR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

add_subdirectory(denoise)
add_subdirectory(renderer)
add_subdirectory(tools)

if(MCNR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# cmake --install build [--prefix DIR]: the executable, the scenes (the default scene is found
# there), the manual and the licence.
install(TARGETS mcnr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mcnr/scenes)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
if(MCNR_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
