#pragma once
// The workbench entry point, called by main() unless --no-gui is given.
//   poise [scene.json] [--size WxH] [--cloud]
//   poise scene.json --screenshot out.png [--size WxH] [--cloud]   (batch: render, write PNG, exit)
// Exit codes: 0 success, 1 failure (no display, rendering or writing failed), 2 bad input or usage.

namespace poise::gui {

/// Sets the default surface format (OpenGL 3.2 core) before creating the QApplication, then opens the
/// main window (with the scene given, if any) or takes the screenshot. Returns the exit code.
int run(int argc, char** argv);

}  // namespace poise::gui
