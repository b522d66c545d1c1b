#include "app/commands.hpp"

namespace eta::app {

const std::vector<Command>& AllCommands() {
  static const std::vector<Command> commands = {
      {"gui", "[--screenshot FILE.png] [--size WxH] [--object NAME] [--domain source|target]",
       "the workbench window (the default); --screenshot draws it offscreen into a PNG", RunGui},
      {"demo", "[--out DIR]", "headless: render the default scene, write images and a report",
       RunDemo},
      {"screenshot", "--out FILE.png [--object NAME] [--view N] [--what rgb|depth|mask|scene]",
       "render one view headless (EGL, no display) and write a PNG", RunScreenshot},
      {"bench render", "[--frames N] [--json]",
       "frames per second of the RGB + depth + mask pass with readback at 640x480",
       RunBenchRender},
      {"assets generate", "[--out DIR]",
       "regenerate the procedural object meshes and the catalogue, deterministically",
       RunAssetsGenerate},
  };
  return commands;
}

}  // namespace eta::app
