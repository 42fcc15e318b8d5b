add_compile_options(${raybench_sanitize_flags})  # empty unless RAYBENCH_SANITIZE (see the top level)
add_library(accels STATIC
  spec.cpp
  params.cpp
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
  kdtree/binned_sah_builder.cpp
)
# Every include names its library from the project root ("accels/bvh/bvh.h").
target_include_directories(accels PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(accels PUBLIC TBB::tbb)
target_compile_definitions(accels PUBLIC RAYBENCH_WITH_EMBREE=$<BOOL:${RAYBENCH_WITH_EMBREE}>
                                         RAYBENCH_WITH_CGAL=$<BOOL:${RAYBENCH_WITH_CGAL}>)

if(RAYBENCH_WITH_EMBREE)
  # Embree's headers stay private to external/embree_accel.cpp.
  target_sources(accels PRIVATE external/embree_accel.cpp)
  target_link_libraries(accels PRIVATE embree)
endif()

if(RAYBENCH_WITH_CGAL)
  # Header-only CGAL 5.5; it brings GMP and MPFR for epeck. Only
  # external/cgal_accel.cpp includes it, and only it is compiled with what
  # CGAL asks of its users (-frounding-math, which would otherwise also stop
  # GCC from folding the float constants of every traversal loop).
  add_library(accels_cgal OBJECT external/cgal_accel.cpp)
  target_include_directories(accels_cgal PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(accels_cgal PRIVATE CGAL::CGAL TBB::tbb)
  target_link_libraries(accels PRIVATE accels_cgal $<LINK_ONLY:CGAL::CGAL>)
endif()
