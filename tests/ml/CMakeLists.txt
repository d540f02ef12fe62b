poise_add_test(NAME test_ml_foundations LABEL ml SOURCES test_ml_foundations.cpp LIBS poise_ml poise_core)
target_include_directories(test_ml_foundations PRIVATE ${CMAKE_SOURCE_DIR}/tests)
poise_add_test(NAME test_diffusion_model LABEL ml SOURCES test_diffusion_model.cpp LIBS poise_ml poise_core)
target_include_directories(test_diffusion_model PRIVATE ${CMAKE_SOURCE_DIR}/tests)
