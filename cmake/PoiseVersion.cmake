# git revision: at configure time for the package's version; at every build for outputs (datasets, model files,
# reports) and --version (poise_git_revision, a generated source of poise_core)
find_package(Git QUIET)
set(POISE_GIT_REVISION "unknown")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE POISE_GIT_REVISION
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT POISE_GIT_REVISION)
    set(POISE_GIT_REVISION "unknown")
  endif()
endif()
if(POISE_BUILD_ML)
  set(POISE_HAVE_ML 1)
else()
  set(POISE_HAVE_ML 0)
endif()
configure_file(${CMAKE_SOURCE_DIR}/cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/poise/version.h @ONLY)
set(POISE_GIT_REVISION_SOURCE ${CMAKE_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(poise_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${POISE_GIT_REVISION_SOURCE}
          -P ${CMAKE_SOURCE_DIR}/cmake/WriteGitRevision.cmake
  BYPRODUCTS ${POISE_GIT_REVISION_SOURCE}
  COMMENT "git revision"
  VERBATIM)
