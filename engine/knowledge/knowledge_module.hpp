#pragma once
// The knowledge half of ETA for one object at a time (docs/method.md §3): encode the first view,
// retrieve the top pool entry, let OPNet predict the start observation when the entry is similar
// enough, and after a grasped object add (f_I, best group) to the pool and train OPNet (L_know).
// The continual runner (headless tables, `eta run`) and the GUI worker both drive this class, so
// retrieval behaves the same everywhere. Torch-free header.
#include <cstdint>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "engine/explore/viewpoints.hpp"
#include "engine/knowledge/encoder.hpp"
#include "engine/knowledge/knowledge_pool.hpp"
#include "engine/knowledge/opnet.hpp"

namespace eta {

// One of the top pool entries for a query (the workbench's retrieval panel).
struct RetrievalCandidate {
  int entry = -1;
  std::string object, category;
  double similarity = 0.0;
  bool matched = false;  // >= the novelty threshold
  int best_group = 0;
  bool has_gnet = false;  // the entry stores an adapted GNet (the pool mode may start from it)
  bool decided = true;    // its object's grasp was decided
  cv::Mat thumbnail;      // the entry's t1 as the encoder saw it (empty for older pools)
};

inline constexpr int kThumbnailHeight = 64;

// Where a recognised object whose pool entry never decided starts (docs/method.md §3): kOpNet,
// OPNet's group for that entry (what the decided entries near it did); kFirstGroup, o1, as a new
// object (its own exploration reached epsilon nowhere, so it says nothing about where to start).
// o1 is the default, chosen on the validation objects' second visits (docs/results.md, "Which view
// decides": KR's EE 0.342 against 0.331).
enum class UndecidedStart { kOpNet, kFirstGroup };
std::string_view ToString(UndecidedStart start);  // "opnet" / "o1"
UndecidedStart ParseUndecidedStart(
    std::string_view text, std::string_view where);  // thumbnails keep the encoder input's aspect

struct RetrievalResult {
  bool queried = false;  // knowledge enabled and a first view was captured
  bool matched = false;  // similarity >= threshold
  int entry = -1;        // top-1 pool entry (-1: empty pool)
  std::string entry_object, entry_category;
  double similarity = 0.0;
  int predicted_group = 0;     // the start group handed to the loop (0 = new object)
  int object_frame_group = 0;  // OPNet's argmax, in the object's frame (when matched)
  // I_t1's mask axis (MaskGeometry), which turns OPNet's group into this placement's world group
  // (docs/method.md §4); NaN without a usable mask (the groups then stay in the world frame).
  double t1_axis_degrees = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> probabilities;    // OPNet's softmax when matched
  std::vector<RetrievalCandidate> top;  // the 3 most similar entries, best first
  cv::Mat thumbnail;                    // the encoder's input, kThumbnailHeight tall (CV_8UC3 RGB)
  double encode_ms = 0.0, retrieve_ms = 0.0;
};

class KnowledgeModule {
 public:
  // `viewpoints` gives the observation groups and how an object's turn moves them (§4).
  KnowledgeModule(ImageEncoder encoder, const ViewpointSettings& viewpoints,
                  double novelty_threshold, OpNetSettings opnet, uint64_t seed);

  // f_I = encoder(first_rgb, first_mask) into `embedding`, then the top-1 entry and OPNet's start
  // group, turned from the object's frame into this placement's by the mask's axis.
  // `first_mask` is the segmenter's object mask of I_t1 (may be empty: central crop, no turn).
  RetrievalResult Retrieve(const cv::Mat& first_rgb, const cv::Mat& first_mask,
                           std::vector<float>& embedding);
  // Appends the entry and trains OPNet on the pool's decided entries; returns L_know after the
  // update (0 while none is decided).
  double Learn(KnowledgeEntry entry);
  // Starts from an earlier pool (e.g. a session's knowledge/pool.etapool): its entries replace
  // this pool's (under this module's novelty threshold) and OPNet is trained on them. A pool of
  // another embedding size, or with a best group beyond this run's observation groups, is an
  // Error(kInvalid) naming both sizes (or the entry) and `where`.
  void Adopt(const KnowledgePool& pool, const std::string& where);

  void set_undecided_start(UndecidedStart start) { undecided_start_ = start; }
  const KnowledgePool& pool() const { return pool_; }
  OpNet& opnet() { return *opnet_; }
  ImageEncoder& encoder() { return encoder_; }

 private:
  // OPNet on the decided entries' best groups in the object's frame; L_know after the update
  // (0 while none is decided).
  double TrainOpNet();

  ImageEncoder encoder_;
  ViewpointSettings viewpoints_;
  KnowledgePool pool_;
  std::unique_ptr<OpNet> opnet_;
  UndecidedStart undecided_start_ = UndecidedStart::kFirstGroup;
};

}  // namespace eta
