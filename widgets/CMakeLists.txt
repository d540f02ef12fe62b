# poise_widgets: the Qt6 + VTK workbench (main window, 3D scene view, scene tree, screenshot mode).
# The only place that includes VTK; VTK is linked PRIVATE. See docs/building.md.

add_library(poise_widgets STATIC
  gui_main.cpp
  main_window.cpp
  file_actions.cpp
  recent_files.cpp
  scene_tree_model.cpp
  scene_view.cpp
  screenshot.cpp
  scene_edit_command.cpp
  body_inspector.cpp
  edit_actions.cpp
  heatmap_scale.cpp
  heatmap_panel.cpp
  placement_panel.cpp
  vtk/vtk_render_widget.cpp
  vtk/scene_props.cpp
)
if(POISE_BUILD_ML)
  # the diffusion model's panels: Denoising, Guidance Studio, Training
  target_sources(poise_widgets PRIVATE denoising_run.cpp denoising_panel.cpp guidance_studio.cpp training_panel.cpp
                 sampler_form.cpp)
endif()
target_include_directories(poise_widgets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(poise_widgets
  PUBLIC poise_app Qt6::Widgets Qt6::OpenGLWidgets Qt6::Charts
  PRIVATE Qt6::OpenGL ${POISE_VTK_MODULES} poise_build_options)
target_compile_definitions(poise_widgets PUBLIC QT_NO_KEYWORDS)
set_target_properties(poise_widgets PROPERTIES AUTOMOC ON)
# register VTK's factories (OpenGL2 classes, FreeType text) from inside the library, so that every
# executable linking poise_widgets (the app and the GUI tests) renders
vtk_module_autoinit(TARGETS poise_widgets MODULES ${POISE_VTK_MODULES})
