add_compile_options(${raybench_sanitize_flags})  # empty unless RAYBENCH_SANITIZE (see the top level)
# The harness as a library (so tests can drive it) plus the thin executable.
add_library(raybench_harness STATIC
  trace.cpp
  accuracy.cpp
  context.cpp
  sha256.cpp
  bench/sweep.cpp
  bench/select.cpp
  bench/resume.cpp
  stability/cases.cpp
  stability/run.cpp
  stability/table.cpp
)

# The commit compiled, checked at every build (a header rewritten only when it changes).
add_custom_target(raybench_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.h
  COMMENT "Recording the compiled commit")
add_dependencies(raybench_harness raybench_build_info)
target_include_directories(raybench_harness PRIVATE ${PROJECT_BINARY_DIR})  # "harness/build_info.h"
target_link_libraries(raybench_harness PUBLIC accels datasets_gen TBB::tbb nlohmann_json::nlohmann_json
                      fmt::fmt benchmark::benchmark tomlplusplus::tomlplusplus OpenSSL::Crypto)

# What a result file's context says about the build that produced it.
get_directory_property(raybench_compile_options COMPILE_OPTIONS)
string(TOUPPER "${CMAKE_BUILD_TYPE}" raybench_build_type_upper)
string(JOIN " " raybench_cxx_flags ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${raybench_build_type_upper}}
       ${raybench_compile_options})
set_source_files_properties(context.cpp PROPERTIES COMPILE_DEFINITIONS
  "RAYBENCH_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\";RAYBENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";RAYBENCH_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";RAYBENCH_CXX_FLAGS=\"${raybench_cxx_flags}\"")

# Running a sweep on Google Benchmark: only the program needs it, and it is
# the harness's slowest translation unit, so the unit tests (and their
# sanitizer build) do without it.
add_library(raybench_bench STATIC bench/run.cpp bench/instructions.cpp)
target_link_libraries(raybench_bench PUBLIC raybench_harness)

add_executable(raybench
  main.cpp
  cli/list.cpp
  cli/gen.cpp
  cli/rays.cpp
  cli/trace.cpp
  cli/bench.cpp
  cli/simplify.cpp
  cli/stability.cpp
)
target_link_libraries(raybench PRIVATE raybench_bench CLI11::CLI11)
# CLI11 2.1 is header-only: GCC spends about 20 s generating its inline code
# in every translation unit that includes it, so the commands compile as one.
set_target_properties(raybench PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)

# Measures what the harness adds over a bare timing loop (issue notes).
add_executable(raybench_overhead bench/overhead_main.cpp)
target_link_libraries(raybench_overhead PRIVATE raybench_harness)
