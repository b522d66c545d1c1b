#include "engine/knowledge/knowledge_module.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>

#include "engine/core/error.hpp"
#include "engine/knowledge/object_crop.hpp"

namespace eta {
namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

OpNetSettings WithShape(OpNetSettings settings, int groups, uint64_t seed) {
  settings.outputs = groups;
  settings.seed = seed;
  return settings;
}

}  // namespace

std::string_view ToString(UndecidedStart start) {
  return start == UndecidedStart::kOpNet ? "opnet" : "o1";
}

UndecidedStart ParseUndecidedStart(std::string_view text, std::string_view where) {
  if (text == "opnet") return UndecidedStart::kOpNet;
  if (text == "o1") return UndecidedStart::kFirstGroup;
  Fail(ErrorKind::kInvalid, std::string(where),
       "expected opnet or o1; got '" + std::string(text) + "'");
}

KnowledgeModule::KnowledgeModule(ImageEncoder encoder, const ViewpointSettings& viewpoints,
                                 double novelty_threshold, OpNetSettings opnet, uint64_t seed)
    : encoder_(std::move(encoder)),
      viewpoints_(viewpoints),
      pool_(encoder_.embedding_dim(), novelty_threshold),
      opnet_(std::make_unique<OpNet>(encoder_.embedding_dim(),
                                     WithShape(opnet, viewpoints.observation_groups, seed))) {
  viewpoints_.Validate();
}

RetrievalResult KnowledgeModule::Retrieve(const cv::Mat& first_rgb, const cv::Mat& first_mask,
                                          std::vector<float>& embedding) {
  RetrievalResult result;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<cv::Mat> inputs = encoder_.InputsFor(first_rgb, first_mask);
  embedding = encoder_.EncodeInputs(inputs);
  result.encode_ms = MsSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  result.queried = true;
  const ObjectCropGeometry geometry = MaskGeometry(first_mask);
  if (geometry.pixels >= kMinObjectPixels) result.t1_axis_degrees = geometry.axis_degrees;
  const Retrieval hit = pool_.Query(embedding);
  result.entry = hit.index;
  result.matched = hit.matched;
  result.similarity = hit.index >= 0 ? hit.similarity : 0.0;
  if (hit.index >= 0) {
    result.entry_object = pool_.object(static_cast<size_t>(hit.index));
    result.entry_category = pool_.category(static_cast<size_t>(hit.index));
  }
  if (hit.matched) {
    const OpNetPrediction prediction =
        opnet_->Predict(pool_.entry(static_cast<size_t>(hit.index)).embedding);
    result.object_frame_group = prediction.group;
    result.predicted_group = ToWorldGroup(prediction.group, result.t1_axis_degrees, viewpoints_);
    if (undecided_start_ == UndecidedStart::kFirstGroup &&
        !pool_.decided(static_cast<size_t>(hit.index)))
      result.predicted_group = 0;
    result.probabilities = prediction.probabilities;
  }
  result.retrieve_ms = MsSince(t1);
  {
    // What the encoder saw, small: the pool entry's and the panel's picture.
    const cv::Mat& input = inputs.front();
    const int width = std::max(1, kThumbnailHeight * input.cols / std::max(1, input.rows));
    cv::resize(input, result.thumbnail, cv::Size(width, kThumbnailHeight), 0, 0, cv::INTER_AREA);
  }
  // For display, outside the timed retrieval: the three most similar entries.
  for (const Retrieval& r : pool_.QueryTop(embedding, 3)) {
    RetrievalCandidate c;
    c.entry = r.index;
    c.object = pool_.object(static_cast<size_t>(r.index));
    c.category = pool_.category(static_cast<size_t>(r.index));
    c.similarity = r.similarity;
    c.matched = r.matched;
    c.best_group = pool_.best_group(static_cast<size_t>(r.index));
    c.has_gnet = static_cast<bool>(pool_.gnet(static_cast<size_t>(r.index)));
    c.decided = pool_.decided(static_cast<size_t>(r.index));
    c.thumbnail = pool_.thumbnail(static_cast<size_t>(r.index));
    result.top.push_back(std::move(c));
  }
  return result;
}

void KnowledgeModule::Adopt(const KnowledgePool& pool, const std::string& where) {
  if (pool.dim() != encoder_.embedding_dim()) {
    Fail(ErrorKind::kInvalid, where,
         "the knowledge pool holds " + std::to_string(pool.dim()) +
             "-value embeddings, the encoder (" + encoder_.info().origin + ") produces " +
             std::to_string(encoder_.embedding_dim()) +
             "; use the encoder the pool was made with (--encoder)");
  }
  const int groups = opnet_->settings().outputs;
  KnowledgePool adopted(pool.dim(), pool_.novelty_threshold());
  adopted.Reserve(pool.size());
  for (size_t k = 0; k < pool.size(); ++k) {
    if (pool.best_group(k) >= groups) {
      Fail(ErrorKind::kInvalid, where,
           "knowledge pool entry " + std::to_string(k) + " ('" + pool.object(k) +
               "') has best group o" + std::to_string(pool.best_group(k) + 1) + ", this run has " +
               std::to_string(groups) + " observation groups");
    }
    adopted.Add(pool.entry(k));
  }
  pool_ = std::move(adopted);
  TrainOpNet();
}

double KnowledgeModule::Learn(KnowledgeEntry entry) {
  pool_.Add(std::move(entry));
  return TrainOpNet();
}

double KnowledgeModule::TrainOpNet() {
  std::vector<std::vector<float>> x;
  std::vector<int> y;
  for (size_t k = 0; k < pool_.size(); ++k) {
    // An undecided entry's best group never reached epsilon: no evidence of where to start.
    if (!pool_.decided(k)) continue;
    x.emplace_back(pool_.embedding(k), pool_.embedding(k) + pool_.dim());
    y.push_back(ToObjectFrameGroup(pool_.best_group(k), pool_.t1_axis_degrees(k), viewpoints_));
  }
  if (x.empty()) return 0.0;
  return opnet_->Train(x, y);
}

}  // namespace eta
