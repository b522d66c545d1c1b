#pragma once
// The workbench GUI: a fixed, resizable layout (Debian's Dear ImGui 1.86 has no docking) of
// controls on the left, the 3D scene in the middle and the camera views on the right.
#include <filesystem>
#include <string>

#include "sim/assets/catalogue.hpp"
#include "sim/scenario/scenario.hpp"

namespace eta::ui {

struct WorkbenchOptions {
  sim::ScenarioSettings scenario;
  std::string weights;  // GG-CNN weights for the loop (empty: the loop is unavailable)
  bool show_help = false;
  int screenshot_steps = 0;  // loop steps to take before a --screenshot
  int width = 1280;
  int height = 720;
};

// Opens a window (needs a display) and runs until it is closed. Returns the process exit code.
int RunWorkbenchWindow(const sim::ObjectCatalogue& catalogue, const WorkbenchOptions& options);

// Draws the same UI into an offscreen EGL framebuffer (no display needed) once the worker has
// finished its start-up commands, and writes the frame as a PNG: the GUI's screenshot test path.
void RenderWorkbenchScreenshot(const sim::ObjectCatalogue& catalogue,
                               const WorkbenchOptions& options, const std::string& png_path);

}  // namespace eta::ui
