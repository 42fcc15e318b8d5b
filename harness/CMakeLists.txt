# The harness as a library (so tests can drive it) plus the thin executable.
add_library(raybench_harness STATIC
  trace.cpp
)
target_include_directories(raybench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(raybench_harness PUBLIC accels datasets_gen TBB::tbb nlohmann_json::nlohmann_json
                      fmt::fmt)

add_executable(raybench
  main.cpp
  cli/list.cpp
  cli/gen.cpp
  cli/rays.cpp
  cli/trace.cpp
)
target_link_libraries(raybench PRIVATE raybench_harness CLI11::CLI11)
