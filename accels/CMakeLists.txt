add_library(accels STATIC
  spec.cpp
  registry.cpp
  bvh/builder.cpp
  bvh/median_builder.cpp
  bvh/binned_sah_builder.cpp
  bvh/sweep_sah_builder.cpp
  bvh/make_bvh.cpp
  grid/grid_build.cpp
  kdtree/kdtree_build.cpp
  kdtree/spatial_median_builder.cpp
  kdtree/sah_builder.cpp
  external/embree_accel.cpp
  external/cgal_accel.cpp
)
target_include_directories(accels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accels PUBLIC TBB::tbb)
# Header-only CGAL 5.5; it brings GMP and MPFR for epeck. Private: only
# external/cgal_accel.cpp includes it.
target_link_libraries(accels PRIVATE CGAL::CGAL)
# Embree's headers stay private to external/embree_accel.cpp.
target_link_libraries(accels PRIVATE embree)
