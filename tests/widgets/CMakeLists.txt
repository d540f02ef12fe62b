# widgets layer: the document (QtCore), the scene tree model (offscreen) and the main window rendering
# with VTK in a QOpenGLWidget (GL: needs an X server, e.g. `xvfb-run -a ctest`; skips on offscreen).
poise_add_test(NAME test_scene_document LABEL widgets SOURCES test_scene_document.cpp LIBS poise_app)
poise_add_test(NAME test_scene_tree_model LABEL widgets SOURCES test_scene_tree_model.cpp LIBS poise_widgets)
poise_add_test(NAME test_recent_files LABEL widgets SOURCES test_recent_files.cpp LIBS poise_widgets)
poise_add_test(NAME test_main_window_gl LABEL widgets SOURCES test_main_window_gl.cpp LIBS poise_widgets GL)
# authoring, undo/redo, inspector validation, jobs off the GUI thread, autosave (offscreen)
poise_add_test(NAME test_workbench_edits LABEL widgets SOURCES test_workbench_edits.cpp LIBS poise_widgets)
# the workbench in a real window: heatmap, placements, screenshots, rendered baselines (GL)
poise_add_test(NAME test_workbench_gl LABEL widgets SOURCES test_workbench_gl.cpp LIBS poise_widgets GL)
# each example scene's heatmap rendered through the batch screenshot path vs tests/widgets/baselines (GL)
poise_add_test(NAME test_render_baselines LABEL widgets SOURCES test_render_baselines.cpp LIBS poise_widgets GL)
# the denoising stepper: sampling off the GUI thread, stepping through the trace, undo (offscreen)
poise_add_test(NAME test_denoising_panel LABEL widgets SOURCES test_denoising_panel.cpp LIBS poise_widgets)
foreach(t test_denoising_panel test_scene_document test_scene_tree_model test_recent_files test_main_window_gl test_workbench_edits test_workbench_gl
          test_render_baselines)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
endforeach()
