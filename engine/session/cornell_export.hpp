#pragma once
// A session as a Cornell-layout grasp dataset, so GG-CNN's loaders (and engine/dataset) can train
// and evaluate on recorded steps: <out>/NN/pcdNNNNr.png, pcdNNNNd.tiff, pcdNNNNcpos.txt, with the
// sub-folder NN = step index / 100 as in the Cornell release (pcd0100 lives in 01/).
#include <filesystem>
#include <string>
#include <vector>

#include "engine/session/session.hpp"

namespace eta {

struct CornellExportOptions {
  int min_votes = 2;            // merged ground truth threshold (see MergedGroundTruth)
  bool annotated_only = false;  // skip steps without any annotation file
  bool overwrite = false;       // allow a non-empty output folder (files are replaced)
};

struct CornellExportSample {
  std::string name;  // "pcd0007"
  int step = 0;
  int rectangles = 0;
  std::vector<std::string> annotators;
};

struct CornellExportReport {
  std::vector<CornellExportSample> samples;
  int rectangles = 0;
  int without_rectangles = 0;  // exported with an empty cpos file
  int skipped_unannotated = 0;
  std::vector<DamagedStep> damaged;  // steps that could not be read, skipped
};

// Writes every intact step (see options) and <out>/eta_export.json (provenance: session, step per
// sample, threshold, the damaged steps left out). A step whose files cannot be read (step.json,
// an image, candidates, its annotations) is skipped and listed in report.damaged; when that
// leaves nothing to export, throws the first damaged step's kind, naming every damaged step, and
// writes no eta_export.json. Refuses a non-empty `out` unless options.overwrite (kInvalid).
CornellExportReport ExportCornell(const SessionReader& session, const std::filesystem::path& out,
                                  const CornellExportOptions& options = {});

// "pcd0007", and its sub-folder "00".
std::string CornellSampleName(int step);
std::string CornellFolderName(int step);

}  // namespace eta
