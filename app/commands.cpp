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
       "[--session DIR] [--json] [--adapt [--views single|multi] [--lr 0.001] [--adapt-steps 10] "
       "[--trainable heads|decoder|all]]",
       "run one object end to end and print a per-step table (JSON summary last)", RunExplore},
      {"bench explore", "[--episodes N] [--object NAME] [--weights W] [--json]",
       "median exploration-step latency by stage (render, detect, segment, hull + score)",
       RunBenchExplore},
      {"dataset generate", "--out DIR [--domain source|target] [--count N] [--seed S] [--objects a,b]",
       "render a Cornell-layout dataset with physics-checked antipodal ground truth",
       RunDatasetGenerate},
      {"predict", "--weights W --depth D.tiff [--rgb R.png] [--crop-origin X,Y] [--top N] [--json]",
       "GNet grasps for one depth image (GG-CNN pipeline), best first", RunPredict},
      {"train",
       "--dataset DIR --out W [--arch ggcnn|ggcnn2] [--epochs N] [--rgb] [--batch 8] "
       "[--batches-per-epoch N] [--lr 0.001] [--split 0.9] [--seed S] [--no-augment] [--json]",
       "pretrain GNet on a Cornell- or Jacquard-layout folder (saves the best validation epoch)",
       RunTrain},
      {"eval", "--dataset DIR --weights W [--from 0] [--to 1] [--top N] [--json]",
       "IoU accuracy of GNet weights on a Cornell- or Jacquard-layout folder", RunEval},
      {"bench gnet",
       "[--iterations N] [--threads N] [--arch ggcnn|ggcnn2] [--weights W] [--depth D.tiff] [--json]",
       "medians of the GNet forward pass, the whole predict call and one batch-8 training step",
       RunBenchGnet},
      {"run", "--objects a,b,c [--seed S] [--session DIR] [--json] [--domain source|target] [--epsilon 4] "
       "[--no-knowledge] [--strategy SE|RV|RO|SO] [--no-adapt] [--views single|multi] [--lr 0.001] "
       "[--adapt-steps 10] [--trainable heads|decoder|all] [--no-rollback] [--novelty 0.95] "
       "[--no-eval] [--weights W] [--encoder E]",
       "a sequence of objects continually: retrieval, exploration, grasp, adaptation, knowledge "
       "update; one line per object",
       RunRun},
      {"bench adapt", "[--objects N] [--pool 100000] [--weights W] [--encoder E] [--json]",
       "median time of one object's GNet adaptation (adapt_ms) and of a 100k-entry pool query "
       "(retrieval_ms_100k), plus the encoder's median encoding time",
       RunBenchAdapt},
      {"train encoder",
       "--out FILE [--seeds N] [--views N] [--steps N] [--width 16] [--input 128] [--seed S] [--json]",
       "train the knowledge encoder on rendered source-object views (supervised contrastive by "
       "category) and report retrieval figures on the target objects",
       RunTrainEncoder},
  };
  return commands;
}

}  // namespace eta::app
