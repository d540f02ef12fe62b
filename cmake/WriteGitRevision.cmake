# run at every build (cmake -P): writes OUTPUT, the definition of poise::kGitRevision, from `git describe` of
# SOURCE_DIR; configure_file leaves the file untouched when the revision is the same, so nothing rebuilds
set(POISE_GIT_REVISION "unknown")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=12
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE POISE_GIT_REVISION
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT POISE_GIT_REVISION)
    set(POISE_GIT_REVISION "unknown")
  endif()
endif()
configure_file(${SOURCE_DIR}/cmake/git_revision.cpp.in ${OUTPUT} @ONLY)
