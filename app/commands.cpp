#include "app/commands.hpp"

namespace eta::app {

const std::vector<Command>& AllCommands() {
  static const std::vector<Command> commands = {
      {"gui",
       "[--weights W] [--encoder E | --no-knowledge] [--no-adapt] [--ros-config FILE] "
       "[--record DIR | --no-record] "
       "[--session DIR [--step N]] [--layout FILE] "
       "[--measure SECONDS] [--max-fps-running 30] [--screenshot FILE.png [--steps N] [--then "
       "OBJ,OBJ] "
       "[--help-overlay] "
       "[--camera-tab views|annotate] [--annotator A] [--tab plots|log|sessions]] [--size WxH] "
       "[--object NAME] [--domain source|target] [--truth] [--source-cache DIR|none] plus the "
       "loop and adaptation flags of eta run",
       "the workbench window (the default); --screenshot draws it offscreen into a PNG", RunGui},
      {"demo",
       "[--out DIR] [--objects comb,knife,fork,toothbrush,comb] [--seed S] [--weights W] "
       "[--encoder E] [--gripper 2f85|2f140] plus the loop and adaptation flags of eta run",
       "headless: the method on a short object sequence; DIR/report.md with the decided views, "
       "truth, and the network's top-1 before / after each adaptation",
       RunDemo},
      {"screenshot",
       "--out FILE.png [--object NAME] [--view N] [--what rgb|depth|mask|scene] | --ui --out "
       "FILE.png [--session DIR --step N] [--compare DIR] [--steps N] [gui options]",
       "render one view, or with --ui the whole workbench GUI, headless (EGL, no display) to a PNG",
       RunScreenshot},
      {"bench render", "[--frames N] [--json]",
       "frames per second of the RGB + depth + mask pass with readback at 640x480", RunBenchRender},
      {"assets generate", "[--out DIR]",
       "regenerate the procedural object meshes and the catalogue, deterministically",
       RunAssetsGenerate},
      {"assets list", "[--mesh-folder DIR [--mesh-scale M] | --catalogue FILE] [--json]",
       "what a folder of your meshes (or a catalogue) offers: name, triangles, bounding box in "
       "metres, texture; which files were skipped and why",
       RunAssetsList},
      {"session info", "SESSION [--json] [--verify] [--min-votes N]",
       "summarise a recorded session: format, steps, objects, models, annotations", RunSessionInfo},
      {"session export-cornell",
       "SESSION --out DIR [--min-votes N] [--annotated-only] [--overwrite]",
       "write a session's steps as a Cornell-layout dataset (rgb, float depth, merged cpos)",
       RunSessionExportCornell},
      {"explore",
       "--object NAME [--strategy SE|RV|RO|SO|knowledge] [--seed S] [--weights W] "
       "[--robot sim|ros [--config FILE] [--confirm-all]] "
       "[--session DIR [--resume]] [--json] [--width-rule ggcnn|opening|gripper] "
       "[--approach vertical|camera] [--approach-margin 0.02] [--finger-depth 0.015] "
       "[--candidates 200] [--peak-spacing 2] [--peak-threshold 0.2] [--epsilon 4] "
       "[--adapt [--views single|multi] [--adapt-trainable decoder|heads|all|biases] "
       "[--adapt-lr 0.001] [--adapt-steps 30] [--adapt-labels 10]]",
       "run one object end to end and print a per-step table (JSON summary last)", RunExplore},
      {"bench explore",
       "[--episodes N] [--object NAME] [--weights W] [--json] [--candidates N] [--peak-spacing PX] "
       "[--peak-threshold Q] [--width-rule R] [--approach vertical|camera] "
       "[--approach-margin 0.02] [--finger-depth 0.015]",
       "median exploration-step latency by stage (render, detect, segment, hull + score)",
       RunBenchExplore},
      {"dataset generate",
       "--out DIR [--domain source|target] [--count SCENES] [--views-per-scene 1] [--seed S] "
       "[--objects a,b] [--max-checked 12] [--max-kept 8] [--geometric-labels N]",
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
       "[--threads 1] [--by-object] [--json]",
       "IoU accuracy of GNet weights (or of the ground truth itself) on a Cornell/Jacquard folder",
       RunEval},
      {"bench gnet",
       "[--iterations N] [--threads N] [--arch ggcnn|ggcnn2] [--weights W] [--depth D.tiff] "
       "[--json]",
       "medians of the GNet forward pass, the whole predict call and one batch-8 training step",
       RunBenchGnet},
      {"bench table",
       "--out DIR [--setting cross-domain|same-domain|both] [--objects 27] [--seed S|0-9] "
       "[--methods baseline,finetune-gt,eta-single,eta-multi,eta-oracle] [--validation] "
       "[--eval-views t1|all] [--truth geometric|checked] [--cache DIR] [--shard I/N] [--weights "
       "W] "
       "[--same-domain-weights W] [--encoder E] [--undecided-start opnet|o1] [--gripper "
       "2f85|2f140] "
       "[--finetune-views 4] "
       "[--finetune-round-steps 100] [--finetune-patience 2] [--finetune-max-steps 1000] "
       "[--finetune-lr 1e-4] [--finetune-labels geometric|checked] [--json] plus the loop and "
       "adaptation flags of eta run",
       "the paper's main tables in simulation: each row's top-1 accuracy (mean ± std over seeds), "
       "decided, EE, executed grasp, success",
       RunBenchTable},
      {"bench ablation",
       "--kind strategies|epsilon|revisit|width|adaptation --out DIR "
       "[--setting cross-domain|same-domain|both] [--objects 27] [--seed S|0-9] [--values a,b] "
       "[--methods M,..] [--validation] [--shard I/N] [--weights W] [--gripper 2f85|2f140] "
       "[--json] plus the flags of bench table",
       "the ablations: start strategy (accuracy, EE), threshold epsilon, first vs second visit, "
       "width rule; adaptation = the validation sweep of the adaptation settings",
       RunBenchAblation},
      {"bench merge", "DIR [--json]",
       "combine the unit results of a sharded benchmark into its tables, CSV and plots",
       RunBenchMerge},
      {"sweep",
       "--out DIR [--seeds 0-9] [--settings cross-domain,same-domain] [--methods ... | "
       "--ablation strategies|epsilon|revisit|width|adaptation] "
       "[--objects N] (--slurm [--partition P] [--time T] [--max-parallel K] [--dry-run] | "
       "--local-jobs J)",
       "seeds x settings x methods as a Slurm job array plus a merge job, or as local processes; "
       "finished units are skipped",
       RunSweep},
      {"run",
       "--objects a,b,c [--seed S] [--session DIR] [--pool FILE] [--source-cache DIR|none] "
       "[--json] "
       "[--domain source|target] "
       "[--no-knowledge] [--strategy SE|RV|RO|SO] [--novelty 0.95] [--no-eval] "
       "[--eval-views t1|all] [--truth geometric|checked] [--oracle] [--weights W] [--encoder E] "
       "[--width-rule "
       "ggcnn|opening|gripper] [--approach vertical|camera] [--approach-margin 0.02] "
       "[--finger-depth 0.015] [--candidates 200] [--peak-spacing 2] [--peak-threshold 0.2] "
       "[--epsilon 4] [--no-adapt] [--views single|multi] [--adapt-trainable "
       "decoder|heads|all|biases] [--adapt-lr 0.001] [--adapt-steps 30] [--adapt-replay 2] "
       "[--adapt-labels 10] [--adapt-guard -1] [--adapt-negatives off-object|everywhere] "
       "[--no-rollback] [--adapt-mode episodic|pool|consolidate|continual] "
       "[--adapt-label-views decided|explored] [--adapt-confirm none|lift] "
       "[--pool-remember lifted|always] "
       "[--consolidate-steps 0] [--consolidate-batch 4] [--consolidate-buffer 64] "
       "[--consolidate-lr 0 (= --adapt-lr)]",
       "a sequence of objects continually: retrieval, exploration, grasp, adaptation, knowledge "
       "update; one line per object",
       RunRun},
      {"bench adapt",
       "[--objects N] [--pool 100000] [--gnet-pool 1000] [--cache DIR (replay source samples)] "
       "[--weights W] [--encoder E] [--json]",
       "median time of one object's GNet adaptation (adapt_ms) and of a 100k-entry pool query "
       "(retrieval_ms_100k), plus the encoder's median encoding time",
       RunBenchAdapt},
      {"bench recognition",
       "[--objects validation|test] [--seed 0-2] [--encoder E | --cross-fit FOLD0.pt,FOLD1.pt] "
       "[--from 0.80] [--to 0.995] "
       "[--step 0.005] [--novelty 0.95] [--png FILE] [--crops FILE.png] [--json]",
       "the novelty threshold's calibration: recognised second visits and false matches of first "
       "visits against the threshold, on the revisit sequences' first views",
       RunBenchRecognition},
      {"bench views",
       "[--objects validation|test] [--seed 0-2] [--weights W] [--out PROFILE.json | --from "
       "PROFILE.json] [--png FILE] [--json] plus the loop flags of eta run",
       "the view profile of the revisit sequences: which viewpoints decide on every placement "
       "(GNet frozen), and from it each start strategy's first- and second-visit EE",
       RunBenchViews},
      {"train encoder",
       "--out FILE [--placements 12] [--steps 600] [--objects-per-batch 16] [--views-per-object 4] "
       "[--lr 1e-3] [--temperature 0.1] [--width 16] [--input 112] [--crop 0.6] [--aspect 1] "
       "[--seed S] [--eval-every 100] "
       "[--novelty 0.95] [--sets source,validation] [--hold-out-fold 0|1] [--mosaic FILE.png] "
       "[--json]",
       "train the knowledge encoder by instance discrimination across placements on the source and "
       "validation objects' first views; the curve: loss and validation recognition",
       RunTrainEncoder},
  };
  return commands;
}

}  // namespace eta::app
