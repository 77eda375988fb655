# CMake generated Testfile for 
# Source directory: /work/wt/denoise
# Build directory: /work/wt/denoise/build-asan
# 
# This file includes the relevant testing commands required for 
# testing this directory and lists subdirectories to be tested as well.
subdirs("denoise")
subdirs("renderer")
subdirs("tools")
subdirs("tests")
