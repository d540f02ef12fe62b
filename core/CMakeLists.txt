# poise_core: the statics library (base, geometry, scene, cloud, statics, placement). No Qt, no VTK, no torch.
# core/src/<subsystem>/, lowest first; a subsystem includes its own and lower subsystems' headers only
# (test_architecture checks it)
add_library(poise_core STATIC
  # base: diagnostics, atomic files, data lookup, limits, parameters, seeded random numbers
  src/base/diagnostics.cpp
  src/base/file_io.cpp
  src/base/data_files.cpp
  src/base/limits.cpp
  src/base/parameters.cpp
  src/base/random.cpp
  src/base/sha256.cpp
  # geometry: poses, mass properties, convex hulls and polyhedra, mesh import
  src/geometry/geometry.cpp
  src/geometry/mass_properties.cpp
  src/geometry/convex_hull.cpp
  src/geometry/convex_polyhedron.cpp
  src/geometry/mesh_import.cpp
  # scene: the scene spec, its files, variations, the bodies' geometry
  src/scene/scene_spec.cpp
  src/scene/scene_io.cpp
  src/scene/variation.cpp
  src/scene/body_geometry.cpp
  # cloud: surface point clouds, PLY/PCD, nearest neighbours
  src/cloud/point_cloud.cpp
  src/cloud/cloud_io.cpp
  src/cloud/nearest_neighbours.cpp
  # statics: contacts, stability, robustness (the LP, the field, the engines by name, a scene's field)
  src/statics/compile.cpp
  src/statics/stability.cpp
  src/statics/robustness_lp.cpp
  src/statics/equilibrium_certificate.cpp
  src/statics/robustness_field.cpp
  src/statics/robustness_engines.cpp
  src/statics/scene_robustness.cpp
  # statics/decoupled: Nadeau & Kelly's decoupled slip/topple engine
  src/statics/decoupled/decoupled_forces.cpp
  src/statics/decoupled/decoupled_slip.cpp
  src/statics/decoupled/decoupled_topple.cpp
  src/statics/decoupled/decoupled_linkage.cpp
  src/statics/decoupled/decoupled_mechanism.cpp
  src/statics/decoupled/decoupled_rotation.cpp
  src/statics/decoupled/robustness_decoupled.cpp
  # placement: validity, settling, the expert planner, datasets
  src/placement/validity.cpp
  src/placement/settle.cpp
  src/placement/planner.cpp
  src/placement/dataset.cpp
  # poise::kGitRevision, written at every build
  ${POISE_GIT_REVISION_SOURCE}
)
set_source_files_properties(${POISE_GIT_REVISION_SOURCE} PROPERTIES GENERATED TRUE)
add_dependencies(poise_core poise_git_revision)
# internal headers sit beside their sources and are included as "statics/equilibrium_lp.h"
target_include_directories(poise_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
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
