# poise_sim: export to simulator formats (MJCF, URDF) and a MuJoCo run of a scene, for a second physical
# opinion beside the statics. MuJoCo's headers are included only in src/simulate.cpp.
find_package(mujoco 2.2 REQUIRED)
add_library(poise_sim STATIC
  src/export.cpp
  src/simulate.cpp
  src/agreement.cpp
)
target_include_directories(poise_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(poise_sim PUBLIC poise_core PRIVATE mujoco::mujoco poise_build_options)
set_target_properties(poise_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
