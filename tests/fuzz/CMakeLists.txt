# libFuzzer targets of the file readers (RAYBENCH_FUZZ=ON, clang only; run by
# scripts/fuzz, DESIGN.md "Fuzzing"). Each reader is compiled here with
# libFuzzer's coverage, AddressSanitizer and UndefinedBehaviorSanitizer; what
# it calls (the registries a sweep is checked against, OpenMesh) is linked
# uninstrumented: it is not what is fuzzed, and leaving it so keeps the build
# short.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RAYBENCH_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()
set(fuzz_instrument -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)

add_library(reader_mesh_io OBJECT ${PROJECT_SOURCE_DIR}/datasets_gen/mesh_io.cpp)
target_link_libraries(reader_mesh_io PUBLIC OpenMeshCore)
add_library(reader_ray_io OBJECT ${PROJECT_SOURCE_DIR}/datasets_gen/rays/ray_io.cpp)
add_library(reader_sweep OBJECT ${PROJECT_SOURCE_DIR}/harness/bench/sweep.cpp ${PROJECT_SOURCE_DIR}/harness/sha256.cpp)
target_link_libraries(reader_sweep PUBLIC accels datasets_gen tomlplusplus::tomlplusplus OpenSSL::Crypto)
foreach(reader reader_mesh_io reader_ray_io reader_sweep)
  target_compile_options(${reader} PRIVATE ${fuzz_instrument})
  target_include_directories(${reader} PUBLIC ${PROJECT_SOURCE_DIR})
endforeach()

set(fuzz_targets "")
# fuzz_target(NAME DRIVER READER [DEFINITION]): the executable fuzz_NAME.
function(fuzz_target name driver reader)
  add_executable(fuzz_${name} ${driver})
  target_compile_options(fuzz_${name} PRIVATE ${fuzz_instrument})
  target_compile_definitions(fuzz_${name} PRIVATE ${ARGN})
  target_link_libraries(fuzz_${name} PRIVATE ${reader})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set(fuzz_targets ${fuzz_targets} fuzz_${name} PARENT_SCOPE)
endfunction()
foreach(format obj off ply stl)
  fuzz_target(${format} mesh_fuzzer.cpp reader_mesh_io RAYBENCH_FUZZ_EXTENSION=".${format}")
endforeach()
fuzz_target(rays rays_fuzzer.cpp reader_ray_io)
fuzz_target(sweep sweep_fuzzer.cpp reader_sweep)
add_custom_target(fuzzers DEPENDS ${fuzz_targets})
