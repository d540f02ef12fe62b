poise_add_test(NAME test_cli LABEL cli SOURCES test_cli.cpp LIBS Qt6::Core)
target_include_directories(test_cli PRIVATE ${CMAKE_SOURCE_DIR}/tests)
add_dependencies(test_cli poise)
