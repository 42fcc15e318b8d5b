cmake_minimum_required(VERSION 3.25)
project(raybench VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Release is CMake's -O3 -DNDEBUG for GCC (CMAKE_CXX_FLAGS_RELEASE, left to the user).
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The instruction set every translation unit is compiled for. The Release
# build uses the building machine's; scripts/test compiles its second
# (sanitizer) build for one x86-64 level below, so every run tests raybench's
# SIMD paths on two ISAs. Results record which (`raybench_isa`).
set(RAYBENCH_MARCH "native" CACHE STRING "-march= value: native, x86-64-v3, x86-64-v2, ... (empty: the compiler's default)")
option(RAYBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The two engines raybench measures against. Without them the in-house
# structures, the harness and their tests build alone (the sanitizer build of
# scripts/test is such a build); `raybench list` shows what was compiled in.
option(RAYBENCH_WITH_EMBREE "Compile in Intel Embree as the accelerator `embree`" ON)
option(RAYBENCH_WITH_CGAL "Compile in CGAL's AABB_tree as the accelerator `cgal`" ON)
# The libFuzzer targets of the file readers (tests/fuzz, scripts/fuzz); clang only.
option(RAYBENCH_FUZZ "Build the readers' libFuzzer targets (tests/fuzz; needs clang)" OFF)

add_compile_options(-Wall -Wextra)
# Below AVX (the sanitizer build's x86-64-v2), 8-lane vectors are passed in
# memory; the compilers warn that this ABI differs from an AVX build's. Every
# such function is inline in one build, so no two ABIs ever meet.
add_compile_options(-Wno-psabi)
# No fused multiply-add contraction: with -march=native GCC would otherwise
# fuse `a*b - c*d` into fma(a, b, -c*d), which rounds the two products
# differently, so the watertight kernel's edge function of a shared edge is
# no longer exactly antisymmetric between its two triangles and rays leak
# through (measured: 30 of 999 rays through a shared edge). Every kernel's
# arithmetic is then exactly what its source says.
add_compile_options(-ffp-contract=off)
if(RAYBENCH_MARCH)
  add_compile_options(-march=${RAYBENCH_MARCH})
endif()
# valgrind, which counts the instructions of `bench --instructions`, emulates
# no AVX-512, so by default the compiler is kept from it: the binary that is
# timed is then the one that is counted, and one build serves the tests of
# both. raybench's SIMD code is written for 4 and 8 lanes; GCC's own use of
# AVX-512 gains it a median 1-13% on an AVX-512 Xeon (PERFORMANCE.md,
# "AVX-512"), which ON buys back at the price of the counts.
option(RAYBENCH_AVX512 "Let the compiler use AVX-512 where RAYBENCH_MARCH has it (valgrind cannot run such a build)" OFF)
if(NOT RAYBENCH_AVX512)
  add_compile_options(-mno-avx512f)
endif()
# The sanitizer build only runs the unit tests: -O1 with line tables keeps it
# quick to compile on two cores while the reports still name file and line.
# The libraries are instrumented (accels/, datasets_gen/, harness/ add
# these flags), the test code calling them is not: it is not what is under
# test, and leaving it out shortens the build.
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g1")
set(raybench_sanitize_flags "")
if(RAYBENCH_SANITIZE)
  set(raybench_sanitize_flags -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Before find_package(CGAL): CGAL's config declares BUILD_TESTING with a
# default of OFF, which would otherwise win on a fresh configure.
include(CTest)

if(RAYBENCH_WITH_EMBREE)
  find_package(embree 3.13 REQUIRED)
endif()
if(RAYBENCH_WITH_CGAL)
  find_package(CGAL REQUIRED)
endif()
# CGAL ships a FindOpenMesh.cmake of its own; take OpenMesh's config instead.
find_package(OpenMesh CONFIG REQUIRED)
find_package(benchmark REQUIRED)  # `raybench bench` runs on it
find_package(TBB REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenSSL REQUIRED)

add_subdirectory(accels)
add_subdirectory(datasets_gen)
add_subdirectory(harness)

if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(RAYBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
