# run at every build (cmake -P): writes OUTPUT, the definition of poise::kGitRevision, from `git describe` of
# SOURCE_DIR; configure_file leaves the file untouched when the revision is the same, so nothing rebuilds
include(${SOURCE_DIR}/cmake/GitRevision.cmake)
poise_git_describe(POISE_GIT_REVISION ${SOURCE_DIR})
configure_file(${SOURCE_DIR}/cmake/git_revision.cpp.in ${OUTPUT} @ONLY)
