# Qt Test executables, one per suite, registered with CTest and labelled by layer.
set(POISE_TEST_ENV
  "POISE_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "POISE_BINARY=$<TARGET_FILE:poise>"
  "QT_XCB_GL_INTEGRATION=xcb_glx"
  # Qt Test's own watchdog (5 min per function by default) would abort a slow function on a busy machine:
  # let CTest's TIMEOUT below be the one budget
  "QTEST_FUNCTION_TIMEOUT=900000")

# poise_add_test(NAME <name> LABEL <label> SOURCES <files...> LIBS <targets...> [GL])
# GL tests need a real X server (xvfb-run); the others run on the offscreen platform.
function(poise_add_test)
  cmake_parse_arguments(T "GL" "NAME;LABEL" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE Qt6::Test ${T_LIBS} poise_build_options)
  target_compile_definitions(${T_NAME} PRIVATE QT_NO_KEYWORDS
    POISE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" POISE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data" POISE_HAVE_ML=${POISE_HAVE_ML})
  set_target_properties(${T_NAME} PROPERTIES AUTOMOC ON)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  set(env ${POISE_TEST_ENV})
  if(NOT T_GL)
    list(APPEND env "QT_QPA_PLATFORM=offscreen")
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS ${T_LABEL} ENVIRONMENT "${env}" TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(app)
add_subdirectory(cli)
if(POISE_BUILD_ML)
  add_subdirectory(ml)
endif()
if(POISE_BUILD_GUI)
  add_subdirectory(widgets)
endif()

# find_package(Poise) from another project: install the development files, build tests/consumer against them
add_test(NAME test_find_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${CMAKE_BINARY_DIR}
         ${CMAKE_SOURCE_DIR} $<TARGET_FILE:poise>)
set_tests_properties(test_find_package PROPERTIES LABELS package TIMEOUT 600)
