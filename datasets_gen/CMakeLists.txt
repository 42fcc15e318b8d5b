add_library(datasets_gen STATIC
  mesh_io.cpp
  scene_cache.cpp
  rays/ray_io.cpp
  generators/registry.cpp
  generators/sphere.cpp
  generators/soup.cpp
  generators/terrain.cpp
  rays/registry.cpp
  rays/random.cpp
  rays/camera.cpp
  rays/inside.cpp
)
target_include_directories(datasets_gen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(datasets_gen PUBLIC accels PRIVATE OpenMeshCore)
