include(GoogleTest)

# raybench_test(NAME source.cpp ...): one GoogleTest executable, its cases
# registered with ctest one by one. test_kernels' precompiled header
# (GoogleTest and the standard headers most tests include) serves every
# other: parsed once, it saves each test a quarter of its compile time, twice
# in a CI run (the Release and the sanitizer build). Every test gets the
# same definitions, as reusing a precompiled header requires.
set(raybench_test_headers <gtest/gtest.h> <algorithm> <cmath> <cstdint> <filesystem> <fstream> <map> <set>
    <span> <string> <vector>)
function(raybench_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE raybench_harness GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE RAYBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(name STREQUAL test_kernels)
    target_precompile_headers(${name} PRIVATE ${raybench_test_headers})
  else()
    target_precompile_headers(${name} REUSE_FROM test_kernels)
  endif()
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
# Keeps DESIGN.md true to the code: reads it from the source tree.
raybench_test(test_design_doc unit/test_design_doc.cpp)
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
