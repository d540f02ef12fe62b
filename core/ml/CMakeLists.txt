# poise_ml: the diffusion placement model (docs/model.md). Torch is included only in src/*.cpp; the public
# headers expose Eigen/std types.
find_package(Torch REQUIRED)
# at::parallel_for is inline in ATen's headers and runs its loop sequentially unless the calling code is
# itself compiled with OpenMP (measured: every guidance and observation loop on one thread, whatever
# --threads said); libgomp is the runtime Debian's LibTorch already uses
find_package(OpenMP REQUIRED)
add_library(poise_ml STATIC
  src/diffusion_schedule.cpp
  src/pose_representation.cpp
  src/observation.cpp
  src/guidance.cpp
  src/guidance_terms.cpp
  src/corrections.cpp
  src/sampler_config.cpp
  src/diffusion_model.cpp
  src/networks.cpp
  src/training.cpp
  src/sampling.cpp
  src/model_file.cpp
  src/scene_input.cpp
  src/parallel.cpp
  src/cpu_kernels.cpp
  src/evaluation.cpp
  src/proposal.cpp
  src/reproduction.cpp
  src/distributed.cpp
)
# the few-row matrix product's loops vectorise only at -O3 (cpu_kernels.cpp)
set_source_files_properties(src/cpu_kernels.cpp PROPERTIES COMPILE_OPTIONS "-O3")
target_include_directories(poise_ml PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(poise_ml PUBLIC poise_core PRIVATE ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS} nlohmann_json::nlohmann_json poise_build_options
                               OpenMP::OpenMP_CXX)
target_compile_options(poise_ml PRIVATE ${TORCH_CXX_FLAGS})
set_target_properties(poise_ml PROPERTIES POSITION_INDEPENDENT_CODE ON)
