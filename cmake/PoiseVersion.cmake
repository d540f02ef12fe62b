# git revision: at configure time for the package's version; at every build for outputs (datasets, model files,
# reports) and --version (poise_git_revision, a generated source of poise_core)
include(GitRevision)
poise_git_describe(POISE_GIT_REVISION ${CMAKE_SOURCE_DIR})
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
