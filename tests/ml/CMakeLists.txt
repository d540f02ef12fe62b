poise_add_test(NAME test_ml_foundations LABEL ml SOURCES test_ml_foundations.cpp LIBS poise_ml poise_core)
target_include_directories(test_ml_foundations PRIVATE ${CMAKE_SOURCE_DIR}/tests)
