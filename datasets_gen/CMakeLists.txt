add_compile_options(${raybench_sanitize_flags})  # empty unless RAYBENCH_SANITIZE (see the top level)
add_library(datasets_gen STATIC
  mesh_io.cpp
  simplify.cpp
  scene_cache.cpp
  rays/ray_io.cpp
  generators/registry.cpp
  generators/sphere.cpp
  generators/soup.cpp
  generators/terrain.cpp
  generators/torus.cpp
  generators/teapot_stadium.cpp
  generators/clusters.cpp
  generators/slivers.cpp
  generators/city.cpp
  generators/menger.cpp
  generators/fan.cpp
  generators/plane.cpp
  generators/coplanar.cpp
  rays/registry.cpp
  rays/random.cpp
  rays/camera.cpp
  rays/inside.cpp
  rays/surface_points.cpp
  rays/diffuse.cpp
  rays/shadow.cpp
  rays/edges.cpp
  rays/grazing.cpp
  rays/axis.cpp
)
target_link_libraries(datasets_gen PUBLIC accels PRIVATE OpenMeshCore OpenMeshTools)
