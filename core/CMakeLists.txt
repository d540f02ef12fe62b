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
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:include>)
# Poise's warnings and sanitizers reach Poise's own targets through poise_core, never an installed consumer
target_link_libraries(poise_core
  PUBLIC Eigen3::Eigen $<BUILD_INTERFACE:poise_build_options>
  PRIVATE nlohmann_json::nlohmann_json assimp::assimp Qhull::qhull_r pcl_common pcl_kdtree pcl_search fcl PkgConfig::CLP Boost::headers)
set_target_properties(poise_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)

# the development files: Poise::core for find_package(Poise) (component "development", not in the .deb)
include(CMakePackageConfigHelpers)
install(TARGETS poise_core EXPORT PoiseTargets ARCHIVE DESTINATION lib COMPONENT development)
install(DIRECTORY include/poise DESTINATION include COMPONENT development)
install(FILES ${CMAKE_BINARY_DIR}/generated/poise/version.h DESTINATION include/poise COMPONENT development)
install(EXPORT PoiseTargets NAMESPACE Poise:: DESTINATION lib/cmake/Poise COMPONENT development)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/PoiseConfig.cmake.in ${CMAKE_BINARY_DIR}/PoiseConfig.cmake
                              INSTALL_DESTINATION lib/cmake/Poise)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/PoiseConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/PoiseConfig.cmake ${CMAKE_BINARY_DIR}/PoiseConfigVersion.cmake
        DESTINATION lib/cmake/Poise COMPONENT development)

if(POISE_BUILD_ML)
  add_subdirectory(ml)
endif()
add_subdirectory(sim)
