# poise_cli: the headless commands that need neither LibTorch nor Qt; the light `poise` front end runs these
# itself and hands the others to poise-full (entry/main_light.cpp). The dispatcher cli/cli.cpp is compiled
# into each executable's command library (poise's own, poise_commands), since it names the commands of both.
add_library(poise_cli STATIC
  cli/command_line.cpp
  cli/scene_commands.cpp
  cli/cloud_command.cpp
  cli/statics_commands.cpp
  cli/compare_command.cpp
  cli/sim_commands.cpp
  cli/loading.cpp
  cli/json_input.cpp
  cli/json_output.cpp
  cli/plan_command.cpp
  cli/dataset_command.cpp
  cli/forward.cpp
  cli/serve_command.cpp
  cli/terminal_progress.cpp
)
target_include_directories(poise_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_cli PUBLIC poise_core poise_sim nlohmann_json::nlohmann_json)

# poise_commands: every command's dispatcher and the ML, chart and manual commands (neither Qt nor the
# document: the CLI holds no Qt; the charts are rendered by poise_charts behind a std-only header)
add_library(poise_commands STATIC
  cli/cli.cpp
  cli/chart_command.cpp
  cli/manual_command.cpp
)
target_include_directories(poise_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_commands PUBLIC poise_cli poise_core PRIVATE nlohmann_json::nlohmann_json poise_charts)
if(POISE_BUILD_ML)
  target_sources(poise_commands PRIVATE cli/ml_commands.cpp cli/reproduce_command.cpp)
  # the paper's Tables I-IV, reproduce's reference: data in reference/, compiled in as text
  set(paper_tables ${CMAKE_SOURCE_DIR}/reference/nadeau2025-tables.json)
  file(READ ${paper_tables} POISE_PAPER_TABLES)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${paper_tables})
  configure_file(cli/paper_tables.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_tables.cpp @ONLY)
  target_sources(poise_commands PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_tables.cpp)
  target_link_libraries(poise_commands PUBLIC poise_ml)
else()
  # train, sample, evaluate, reproduce and model say that this build has no model
  target_sources(poise_commands PRIVATE cli/no_ml_commands.cpp)
endif()

# poise_app: the scene document, its edits, autosave and the jobs the workbench runs (Qt6::Core only);
# the jobs write their files with the commands' JSON forms
add_library(poise_app STATIC
  document/scene_document.cpp
  document/scene_edits.cpp
  document/autosave.cpp
  jobs/job.cpp
  jobs/statics_jobs.cpp
  jobs/sim_jobs.cpp
)
target_include_directories(poise_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/document)
target_link_libraries(poise_app PUBLIC poise_commands poise_cli poise_core Qt6::Core PRIVATE nlohmann_json::nlohmann_json)
if(POISE_BUILD_ML)
  target_sources(poise_app PRIVATE jobs/ml_jobs.cpp)
endif()
target_compile_definitions(poise_app PUBLIC QT_NO_KEYWORDS)
set_target_properties(poise_app PROPERTIES AUTOMOC ON)

# poise_charts: the reproduction report's PNG charts (Qt Charts, rendered off screen); only std types in
# its header, so that the commands hold no Qt
add_library(poise_charts STATIC charts/report_charts.cpp)
target_include_directories(poise_charts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_charts PUBLIC poise_core PRIVATE Qt6::Charts Qt6::Widgets poise_build_options)
