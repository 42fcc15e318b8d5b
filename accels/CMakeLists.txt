add_library(accels STATIC
  spec.cpp
  registry.cpp
  grid/grid_build.cpp
  external/embree_accel.cpp
)
target_include_directories(accels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accels PUBLIC TBB::tbb)
# Embree's headers stay private to external/embree_accel.cpp.
target_link_libraries(accels PRIVATE embree)
