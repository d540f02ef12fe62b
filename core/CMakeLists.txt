# poise_core: geometry, scene spec + files, mass properties, clouds. No Qt, no VTK, no torch.
add_library(poise_core STATIC
  src/diagnostics.cpp
  src/file_io.cpp
  src/data_files.cpp
  src/limits.cpp
  src/geometry.cpp
  src/scene_spec.cpp
  src/parameters.cpp
  src/scene_io.cpp
  src/mass_properties.cpp
  src/mesh_import.cpp
  src/convex_hull.cpp
  src/body_geometry.cpp
  src/random.cpp
  src/variation.cpp
  src/point_cloud.cpp
  src/cloud_io.cpp
  src/nearest_neighbours.cpp
  src/convex_polyhedron.cpp
  src/compile.cpp
  src/stability.cpp
  src/robustness_lp.cpp
  src/equilibrium_certificate.cpp
  src/robustness_field.cpp
  src/decoupled_forces.cpp
  src/decoupled_slip.cpp
  src/decoupled_topple.cpp
  src/decoupled_linkage.cpp
  src/decoupled_mechanism.cpp
  src/decoupled_rotation.cpp
  src/robustness_decoupled.cpp
  src/robustness_engines.cpp
  src/scene_robustness.cpp
  src/validity.cpp
  src/settle.cpp
  src/planner.cpp
  src/dataset.cpp
)
target_include_directories(poise_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
target_link_libraries(poise_core
  PUBLIC Eigen3::Eigen poise_build_options
  PRIVATE nlohmann_json::nlohmann_json assimp::assimp Qhull::qhull_r pcl_common pcl_kdtree pcl_search fcl PkgConfig::CLP Boost::headers)
set_target_properties(poise_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_subdirectory(ml)
add_subdirectory(sim)
