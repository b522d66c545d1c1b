#include "engine/session/cornell_export.hpp"

#include <map>
#include <string>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/dataset/images.hpp"
#include "engine/dataset/rectangles.hpp"
#include "engine/session/format.hpp"

namespace eta {

namespace fs = std::filesystem;
using nlohmann::json;

std::string CornellSampleName(int step) { return "pcd" + session_format::StepName(step); }

std::string CornellFolderName(int step) {
  std::string folder = std::to_string(step / 100);
  if (folder.size() < 2) folder.insert(0, 2 - folder.size(), '0');
  return folder;
}

CornellExportReport ExportCornell(const SessionReader& session, const fs::path& out,
                                  const CornellExportOptions& options) {
  if (options.min_votes < 0) Fail(ErrorKind::kInvalid, "--min-votes", "must be >= 0");
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) Fail(ErrorKind::kInvalid, out.string(), "is not a directory");
    if (!options.overwrite && !fs::is_empty(out, ec)) {
      Fail(ErrorKind::kInvalid, out.string(),
           "output folder is not empty (pass overwrite / --overwrite to replace files in it)");
    }
  }
  fs::create_directories(out, ec);
  if (ec) Fail(ErrorKind::kIo, out.string(), "cannot create the output folder: " + ec.message());

  CornellExportReport report;
  json samples = json::array();
  for (const StepEntry& entry : session.steps()) {
    // Reading is per step: a damaged step is data lost, not a reason to lose the others. Writing
    // errors (the output side) still stop the export.
    std::map<std::string, std::vector<GraspRectangle>> annotations;
    StepData step;
    std::vector<GraspRectangle> rectangles;
    try {
      annotations = session.LoadAnnotations(entry.index);
      if (options.annotated_only && annotations.empty()) {
        ++report.skipped_unannotated;
        continue;
      }
      step = session.LoadStep(entry.index);
      rectangles = session.MergedGroundTruth(entry.index, options.min_votes);
    } catch (const Error& e) {
      report.damaged.push_back({entry.index, e.kind(), e.what()});
      continue;
    }
    const fs::path folder = out / CornellFolderName(entry.index);
    const std::string name = CornellSampleName(entry.index);
    WriteRgbImage(folder / (name + "r.png"), step.rgb);
    WriteDepthTiff(folder / (name + "d.tiff"), step.depth);
    WriteCornellRectangles(folder / (name + "cpos.txt"), rectangles);

    CornellExportSample sample;
    sample.name = name;
    sample.step = entry.index;
    sample.rectangles = static_cast<int>(rectangles.size());
    for (const auto& [annotator, list] : annotations) sample.annotators.push_back(annotator);
    report.rectangles += sample.rectangles;
    if (rectangles.empty()) ++report.without_rectangles;
    samples.push_back({{"name", name},
                       {"folder", CornellFolderName(entry.index)},
                       {"step", entry.index},
                       {"rectangles", sample.rectangles},
                       {"annotators", sample.annotators}});
    report.samples.push_back(std::move(sample));
  }
  if (report.samples.empty() && !report.damaged.empty()) {
    std::string message = "nothing exported: every step that would be exported is damaged";
    for (const DamagedStep& damaged : report.damaged) {
      message += "; step " + std::to_string(damaged.index) + ": " + damaged.error;
    }
    Fail(report.damaged.front().kind, session.dir().string(), message);
  }
  json damaged_steps = json::array();
  for (const DamagedStep& damaged : report.damaged) {
    damaged_steps.push_back({{"step", damaged.index}, {"error", damaged.error}});
  }
  const json provenance = {{"session", session.dir().string()},
                           {"session_name", session.name()},
                           {"session_format_version", session.format_version()},
                           {"exported_at", session_format::NowIso8601()},
                           {"tool_version", session_format::BuildToolVersion()},
                           {"min_votes", options.min_votes},
                           {"annotated_only", options.annotated_only},
                           {"samples", samples},
                           {"damaged_steps", damaged_steps}};
  WriteFileAtomic(out / "eta_export.json", session_format::Dump(provenance, "eta_export.json"));
  return report;
}

}  // namespace eta
