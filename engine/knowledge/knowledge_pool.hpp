#pragma once
// The knowledge pool (docs/method.md §3): one entry per explored object — its first-view embedding
// ResNet(I_t1), the observation group whose best score won, whether a grasp was decided, the
// object's name and category, where the entry came from, and a thumbnail of the encoder's view.
// Retrieval is the exact brute-force cosine top-1:
//
//   delta_k = f_I . v_k / (|f_I| |v_k|);  k* = argmax delta_k (ties: the lower index);
//   new object  <=>  every delta_k < novelty_threshold, i.e. matched iff delta_k* >= it
//   (0.95 by default, the paper's, kept by the calibration on the validation objects:
//   docs/method.md §3).
//
// Speed: the embeddings are one contiguous row-major float matrix; a query is one Eigen
// matrix-vector product scaled by the stored inverse row norms, after which every row whose float
// score is within a safe bound of the maximum is re-scored in double exactly as CosineSimilarity
// does. The result is therefore the double-precision brute-force top-1, bit for bit, including at
// the threshold edge. Torch-free.
//
// An entry may also carry the GNet adapted on its object (docs/method.md §7, "Where knowledge
// lives"): the `pool` adaptation mode starts a recognised object from it.
//
// Pool file (little-endian), written atomically:
//   "ETAKPOOL" | u32 version (2) | u32 dim | u64 count | f64 novelty_threshold
//   count x { i32 best_group | str object | str category | str provenance | dim x f32 |
//             u32 tensors (0 = no GNet) | tensors x { str name | u32 rank | rank x i64 |
//             numel x f32 } | u8 decided | u16 width | u16 height | width x height x 3 u8 RGB |
//             f64 t1_axis_degrees (NaN: unknown) }
//   u64 FNV-1a 64 of every preceding byte        (str = u32 length + UTF-8 bytes, <= 4096)
// Older versions still load: version 3 (no t1 axis: start groups stay in the world frame),
// version 2 (no decided flag or thumbnail either: decided, no picture) and version 1 (no GNet
// either); load_note() says what is missing.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/gnet/state_dict.hpp"

namespace eta {

inline constexpr int kKnowledgePoolVersion = 4;
inline constexpr int kMaxThumbnailSide = 256;
// docs/method.md §3, "Novelty threshold": on the validation objects (cross-fitted) the paper's 0.95
// recognises 92.6 % of the revisits with 3.7 % false matches, so it stays.
inline constexpr double kDefaultNoveltyThreshold = 0.95;
inline constexpr double kPaperNoveltyThreshold = 0.95;

struct KnowledgeEntry {
  std::vector<float> embedding;  // D values, as the encoder produced them (not normalised)
  int best_group = 0;            // 0-based observation group o_{k+1} whose best S won
  std::string object;
  std::string category;
  std::string provenance;  // e.g. "run seed 3, object 5 (target domain)"
  // The GNet adapted on this object (null: none stored). Shared: entries are copied cheaply.
  std::shared_ptr<const StateDict> gnet;
  bool decided = true;  // a view reached epsilon (OPNet learns from decided entries only)
  cv::Mat thumbnail;    // CV_8UC3 RGB, sides <= kMaxThumbnailSide, or empty
  // The t1 mask's principal axis (MaskGeometry), which turns the best group into the object's
  // frame (docs/method.md §4); NaN: unknown (no mask, or an older pool).
  double t1_axis_degrees = std::numeric_limits<double>::quiet_NaN();
};

struct Retrieval {
  bool matched = false;      // top similarity >= the novelty threshold
  int index = -1;            // top-1 entry (also when not matched); -1 for an empty pool
  double similarity = -2.0;  // its cosine similarity (-2 for an empty pool)
};

class KnowledgePool {
 public:
  explicit KnowledgePool(int dim, double novelty_threshold = kDefaultNoveltyThreshold);

  // Error(kInvalid) for a wrong dimension, non-finite values, a zero vector, a negative group or a
  // thumbnail that is not CV_8UC3 within kMaxThumbnailSide.
  void Add(KnowledgeEntry entry);
  void Reserve(size_t count);
  Retrieval Query(const std::vector<float>& embedding) const;
  Retrieval Query(const float* embedding) const;
  // The reference: double-precision cosine against every entry, QueryTop's first (tests and
  // benchmarks).
  Retrieval QueryBruteForce(const std::vector<float>& embedding) const;
  // The `k` most similar entries, best first (double-precision cosine, ties: the lower index);
  // `matched` says whether each reaches the novelty threshold. For display: O(size x dim).
  std::vector<Retrieval> QueryTop(const std::vector<float>& embedding, int k) const;

  int dim() const { return dim_; }
  size_t size() const { return groups_.size(); }
  bool empty() const { return groups_.empty(); }
  double novelty_threshold() const { return threshold_; }
  KnowledgeEntry entry(size_t index) const;
  const float* embedding(size_t index) const { return matrix_.data() + index * dim_; }
  int best_group(size_t index) const { return groups_[index]; }
  const std::string& object(size_t index) const { return objects_[index]; }
  const std::string& category(size_t index) const { return categories_[index]; }
  const std::shared_ptr<const StateDict>& gnet(size_t index) const { return gnets_[index]; }
  bool decided(size_t index) const { return decided_[index] != 0; }
  const cv::Mat& thumbnail(size_t index) const { return thumbnails_[index]; }
  double t1_axis_degrees(size_t index) const { return axes_[index]; }
  size_t entries_with_gnet() const;
  // Error(kInvalid) naming the first entry whose stored GNet does not have exactly the parameters
  // (names and shapes) of `network` (another architecture or input channels); `what` names it.
  void CheckGnetsFit(const StateDict& network, std::string_view what) const;
  // Why an older file loaded with less than this build stores (empty when nothing to say).
  const std::string& load_note() const { return load_note_; }

  std::string Serialize() const;
  // `where` names the source in errors: bad magic / truncation / checksum / bad values -> kParse,
  // a newer version -> kUnsupported.
  static KnowledgePool Deserialize(std::string_view bytes, std::string_view where);
  void Save(const std::filesystem::path& path) const;            // atomic
  static KnowledgePool Load(const std::filesystem::path& path);  // kNotFound when absent

 private:
  int dim_;
  double threshold_;
  std::vector<float> matrix_;     // size() x dim_, row-major, as added
  std::vector<double> norms_;     // |v_k| in double
  std::vector<float> inv_norms_;  // 1 / |v_k| for the float pass
  std::vector<int> groups_;
  std::vector<std::string> objects_, categories_, provenance_;
  std::vector<std::shared_ptr<const StateDict>> gnets_;
  std::vector<uint8_t> decided_;
  std::vector<cv::Mat> thumbnails_;
  std::vector<double> axes_;
  std::string load_note_;
};

}  // namespace eta
