include(GoogleTest)

# raybench_test(NAME source.cpp ...): one GoogleTest executable, its cases
# registered with ctest one by one.
function(raybench_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE raybench_harness GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST)
  add_dependencies(raybench_unit_tests ${name})
endfunction()

# Every unit test executable, and nothing else: what the sanitizer build of
# scripts/test compiles (the program itself is tested by pytest, on the
# Release build).
add_custom_target(raybench_unit_tests)

raybench_test(test_kernels unit/test_kernels.cpp)
raybench_test(test_spec unit/test_spec.cpp)
raybench_test(test_sweep unit/test_sweep.cpp)
target_compile_definitions(test_sweep PRIVATE RAYBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Keeps DESIGN.md true to the code: reads it from the source tree.
raybench_test(test_design_doc unit/test_design_doc.cpp)
target_compile_definitions(test_design_doc PRIVATE RAYBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
raybench_test(test_accelerators unit/test_accelerators.cpp)
raybench_test(test_mesh_io unit/test_mesh_io.cpp)
raybench_test(test_ray_io unit/test_ray_io.cpp)
raybench_test(test_generators unit/test_generators.cpp)
raybench_test(test_catalogue unit/test_catalogue.cpp)
raybench_test(test_grid unit/test_grid.cpp)
raybench_test(test_kdtree unit/test_kdtree.cpp)
raybench_test(test_bvh unit/test_bvh.cpp)
raybench_test(test_stability unit/test_stability.cpp)
raybench_test(test_ray_kinds unit/test_ray_kinds.cpp)
raybench_test(test_scene_cache unit/test_scene_cache.cpp)
if(RAYBENCH_WITH_EMBREE)
  raybench_test(test_embree unit/test_embree.cpp)
endif()
if(RAYBENCH_WITH_CGAL)
  raybench_test(test_cgal unit/test_cgal.cpp)
endif()
