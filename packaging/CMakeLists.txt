# What an installed Poise has beside its executables, and the .deb of it all (`cpack -G DEB` in the build
# folder; scripts/package.sh builds, installs, checks and removes it).
#   <prefix>/share/poise/scenes    benchmark scenes, meshes, objects/ (cube, plate, bracket)  (the data folder: poise/base/data_files.h)
#   <prefix>/share/poise/models    the trained models and their cards
#   <prefix>/share/poise/cluster   Slurm and Kubernetes job files (dataset job arrays, distributed training)
#   <prefix>/share/doc/poise       README, docs/, copyright, changelog
#   <prefix>/share/man/man1        poise.1.gz              made by `poise-full --no-gui manual`
#   <prefix>/share/bash-completion/completions/poise      made by `poise-full --no-gui completion bash`

install(DIRECTORY ${CMAKE_SOURCE_DIR}/scenes/ DESTINATION share/poise/scenes COMPONENT application)
file(GLOB POISE_MODEL_FILES ${CMAKE_SOURCE_DIR}/models/*.pt ${CMAKE_SOURCE_DIR}/models/*.md
     ${CMAKE_SOURCE_DIR}/models/*.evaluation.json ${CMAKE_SOURCE_DIR}/models/*.png)
install(FILES ${POISE_MODEL_FILES} DESTINATION share/poise/models COMPONENT application)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/packaging/copyright
        DESTINATION share/doc/poise COMPONENT application)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/docs/ DESTINATION share/doc/poise/docs COMPONENT application)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/packaging/cluster/ DESTINATION share/poise/cluster USE_SOURCE_PERMISSIONS
        COMPONENT application)

# the Debian version: the project version, then the git revision it was built from
string(REPLACE "-" "." debian_revision "${POISE_GIT_REVISION}")
if(POISE_GIT_REVISION STREQUAL "unknown")
  set(POISE_DEBIAN_UPSTREAM ${PROJECT_VERSION})
else()
  set(POISE_DEBIAN_UPSTREAM "${PROJECT_VERSION}+git${debian_revision}")
endif()
set(POISE_DEBIAN_VERSION "${POISE_DEBIAN_UPSTREAM}-1")
execute_process(COMMAND date -u -R -d "${POISE_RELEASE_DATE}" OUTPUT_VARIABLE POISE_RELEASE_DATE_RFC2822
                OUTPUT_STRIP_TRAILING_WHITESPACE)
configure_file(changelog.in ${CMAKE_CURRENT_BINARY_DIR}/changelog @ONLY)

# generated documents, from the executable's own option tables (a build folder's data: the source tree)
set(generated ${CMAKE_CURRENT_BINARY_DIR})
add_custom_command(
  OUTPUT ${generated}/poise.1.gz ${generated}/poise.bash ${generated}/changelog.Debian.gz
  COMMAND ${CMAKE_COMMAND} -E env POISE_DATA_DIR=${CMAKE_SOURCE_DIR} $<TARGET_FILE:poise-full> --no-gui manual
          --out ${generated}/poise.1
  COMMAND gzip -n -9 -f ${generated}/poise.1
  COMMAND ${CMAKE_COMMAND} -E env POISE_DATA_DIR=${CMAKE_SOURCE_DIR} $<TARGET_FILE:poise-full> --no-gui completion bash
          --out ${generated}/poise.bash
  COMMAND gzip -n -9 -c ${generated}/changelog > ${generated}/changelog.Debian.gz
  DEPENDS poise-full ${generated}/changelog
  COMMENT "Generating the poise(1) manual page and the bash completion"
  VERBATIM)
if(POISE_SANITIZE)
  add_custom_target(poise_documents DEPENDS ${generated}/poise.1.gz ${generated}/poise.bash)
else()
  add_custom_target(poise_documents ALL DEPENDS ${generated}/poise.1.gz ${generated}/poise.bash)
endif()
install(FILES ${generated}/poise.1.gz DESTINATION share/man/man1 COMPONENT application)
file(CREATE_LINK poise.1.gz ${generated}/poise-full.1.gz SYMBOLIC)  # poise-full runs the same commands
install(FILES ${generated}/poise-full.1.gz DESTINATION share/man/man1 COMPONENT application)
install(FILES ${generated}/poise.bash DESTINATION share/bash-completion/completions RENAME poise
        COMPONENT application)
install(FILES ${generated}/changelog.Debian.gz DESTINATION share/doc/poise COMPONENT application)

set(CPACK_PACKAGE_NAME poise)
set(CPACK_PACKAGE_VENDOR "Poise developers")
set(CPACK_PACKAGE_CONTACT "Poise developers <dev@poise.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "A Qt6 workbench and batch tool: build or import multi-object scenes,\n"
    "compute where they can take load (robustness heatmaps), generate training\n"
    "data with an expert planner, train and sample a diffusion model of stable\n"
    "placements with physics guidance, and evaluate it. Ships the benchmark\n"
    "scenes, the cube object and the trained models.")
string(REPLACE ";" "" CPACK_DEBIAN_PACKAGE_DESCRIPTION "${CPACK_DEBIAN_PACKAGE_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${POISE_DEBIAN_UPSTREAM})
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_GENERATOR DEB)
# the .deb is the application; the development files (Poise::core) are installed with --component development
set(CPACK_INSTALL_CMAKE_PROJECTS "${CMAKE_BINARY_DIR};Poise;application;/")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${PROJECT_HOMEPAGE_URL}")
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
