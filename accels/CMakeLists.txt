add_library(accels STATIC
  spec.cpp
  registry.cpp
  grid/grid_build.cpp
)
target_include_directories(accels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accels PUBLIC TBB::tbb)
