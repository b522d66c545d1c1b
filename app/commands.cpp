#include "app/commands.hpp"

namespace eta::app {

const std::vector<Command>& AllCommands() {
  static const std::vector<Command> commands = {
      {"gui",
       "[--weights W] [--screenshot FILE.png [--steps N] [--help-overlay]] [--size WxH] "
       "[--object NAME] [--domain source|target]",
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
      {"session info", "SESSION [--json] [--verify] [--min-votes N]",
       "summarise a recorded session: format, steps, objects, models, annotations", RunSessionInfo},
      {"session export-cornell",
       "SESSION --out DIR [--min-votes N] [--annotated-only] [--overwrite]",
       "write a session's steps as a Cornell-layout dataset (rgb, float depth, merged cpos)",
       RunSessionExportCornell},
      {"explore",
       "--object NAME [--strategy SE|RV|RO|SO|knowledge] [--epsilon 4] [--seed S] [--weights W] "
       "[--session DIR] [--json]",
       "run one object end to end and print a per-step table (JSON summary last)", RunExplore},
      {"bench explore", "[--episodes N] [--object NAME] [--weights W] [--json]",
       "median exploration-step latency by stage (render, detect, segment, hull + score)",
       RunBenchExplore},
      {"dataset generate",
       "--out DIR [--domain source|target] [--count SCENES] [--views-per-scene 1] [--seed S] "
       "[--objects a,b]",
       "render a Cornell-layout dataset with physics-checked antipodal ground truth",
       RunDatasetGenerate},
      {"predict", "--weights W --depth D.tiff [--rgb R.png] [--crop-origin X,Y] [--top N] [--json]",
       "GNet grasps for one depth image (GG-CNN pipeline), best first", RunPredict},
      {"train",
       "--dataset DIR --out W [--arch ggcnn|ggcnn2] [--epochs N] [--rgb] [--batch 8] "
       "[--batches-per-epoch N] [--lr 0.001] [--split 0.9] [--seed S] [--no-augment] [--limit N] "
       "[--init W] [--threads 1] "
       "[--json]",
       "pretrain GNet on a Cornell- or Jacquard-layout folder (saves the best validation epoch)",
       RunTrain},
      {"eval",
       "--dataset DIR (--weights W | --oracle rectangles|targets) [--from 0] [--to 1] "
       "[--begin I --end J] [--top N] "
       "[--threads 1] [--json]",
       "IoU accuracy of GNet weights (or of the ground truth itself) on a Cornell/Jacquard folder",
       RunEval},
      {"bench gnet",
       "[--iterations N] [--threads N] [--arch ggcnn|ggcnn2] [--weights W] [--depth D.tiff] [--json]",
       "medians of the GNet forward pass, the whole predict call and one batch-8 training step",
       RunBenchGnet},
  };
  return commands;
}

}  // namespace eta::app
