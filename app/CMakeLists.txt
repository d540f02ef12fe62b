# poise_cli: the headless commands that need neither LibTorch nor Qt; the light `poise` front end runs these
# itself and hands the others to poise-full (main_light.cpp). The dispatcher cli/cli.cpp is compiled into
# each executable (and poise_app), since it names the commands of both libraries.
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

# poise_app: the ML and chart commands and the document/jobs shared with the GUI (Qt6::Core only)
add_library(poise_app STATIC
  cli/cli.cpp
  cli/chart_command.cpp
  cli/manual_command.cpp
  scene_document.cpp
  scene_edits.cpp
  jobs/job.cpp
  jobs/statics_jobs.cpp
  jobs/sim_jobs.cpp
  autosave.cpp
)
target_include_directories(poise_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_app PUBLIC poise_cli poise_core Qt6::Core PRIVATE nlohmann_json::nlohmann_json)
if(POISE_BUILD_ML)
  target_sources(poise_app PRIVATE cli/ml_commands.cpp cli/reproduce_command.cpp jobs/ml_jobs.cpp)
  # the paper's Tables I-IV, reproduce's reference: data in reference/, compiled in as text
  set(paper_tables ${CMAKE_SOURCE_DIR}/reference/nadeau2025-tables.json)
  file(READ ${paper_tables} POISE_PAPER_TABLES)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${paper_tables})
  configure_file(cli/paper_tables.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_tables.cpp @ONLY)
  target_sources(poise_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/paper_tables.cpp)
  target_link_libraries(poise_app PUBLIC poise_ml)
else()
  # train, sample, evaluate, reproduce and model say that this build has no model
  target_sources(poise_app PRIVATE cli/no_ml_commands.cpp)
endif()
target_compile_definitions(poise_app PUBLIC QT_NO_KEYWORDS)
set_target_properties(poise_app PROPERTIES AUTOMOC ON)

# poise_charts: the reproduction report's PNG charts (Qt Charts, rendered off screen); only std types in
# its header, so poise_app itself stays on Qt6::Core
add_library(poise_charts STATIC charts/report_charts.cpp)
target_include_directories(poise_charts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_charts PUBLIC poise_core PRIVATE Qt6::Charts Qt6::Widgets poise_build_options)
target_link_libraries(poise_app PRIVATE poise_charts)
