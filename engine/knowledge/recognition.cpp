#include "engine/knowledge/recognition.hpp"

#include <array>
#include <cmath>
#include <map>

#include "engine/core/error.hpp"
#include "engine/knowledge/encoder.hpp"

namespace eta {

std::vector<RecognitionTop> TopMatches(const std::vector<RecognitionVisit>& visits) {
  std::vector<RecognitionTop> out(visits.size());
  std::map<std::string, int> seen;
  for (size_t i = 0; i < visits.size(); ++i) {
    out[i].second = seen[visits[i].object]++ > 0;
    for (size_t j = 0; j < i; ++j) {
      const double similarity = CosineSimilarity(visits[i].embedding, visits[j].embedding);
      if (similarity > out[i].similarity) {
        out[i].similarity = similarity;
        out[i].entry = static_cast<int>(j);
      }
    }
  }
  return out;
}

std::vector<RecognitionPoint> RecognitionCurve(
    const std::vector<std::vector<RecognitionVisit>>& sequences,
    const std::vector<double>& thresholds) {
  // counts[t]: recognised second visits, false matches, of which the same category.
  std::vector<std::array<double, 3>> counts(thresholds.size(), {0.0, 0.0, 0.0});
  int firsts = 0, seconds = 0;
  for (const auto& visits : sequences) {
    const std::vector<RecognitionTop> tops = TopMatches(visits);
    for (size_t i = 0; i < visits.size(); ++i) {
      const bool second = tops[i].second;
      if (!visits[i].counted) continue;
      (second ? seconds : firsts) += 1;
      if (tops[i].entry < 0) continue;  // an empty pool: new
      const RecognitionVisit& top = visits[static_cast<size_t>(tops[i].entry)];
      const bool same = top.object == visits[i].object;
      const bool same_category = top.category == visits[i].category;
      for (size_t t = 0; t < thresholds.size(); ++t) {
        if (tops[i].similarity < thresholds[t]) continue;
        if (second && same) counts[t][0] += 1;
        if (!second && !same) counts[t][1] += 1;
        if (!second && !same && same_category) counts[t][2] += 1;
      }
    }
  }
  if (seconds == 0) Fail(ErrorKind::kInvalid, "recognition sequences", "no object is shown twice");
  std::vector<RecognitionPoint> curve(thresholds.size());
  for (size_t t = 0; t < thresholds.size(); ++t) {
    curve[t].threshold = thresholds[t];
    curve[t].recognised = counts[t][0] / seconds;
    curve[t].false_match = firsts == 0 ? 0.0 : counts[t][1] / firsts;
    curve[t].same_category = firsts == 0 ? 0.0 : counts[t][2] / firsts;
  }
  return curve;
}

double ChooseNoveltyThreshold(const std::vector<RecognitionPoint>& curve, double preferred,
                              double recognised, double false_match) {
  if (curve.empty()) Fail(ErrorKind::kInvalid, "novelty threshold", "empty recognition curve");
  for (const auto& p : curve) {
    if (std::abs(p.threshold - preferred) < 1e-9 && p.recognised >= recognised &&
        p.false_match <= false_match)
      return preferred;
  }
  const RecognitionPoint* best = nullptr;
  const RecognitionPoint* best_within = nullptr;
  for (const auto& p : curve) {
    const double margin = p.recognised - p.false_match;
    if (!best || margin > best->recognised - best->false_match) best = &p;
    if (p.false_match <= false_match &&
        (!best_within || margin > best_within->recognised - best_within->false_match))
      best_within = &p;
  }
  return (best_within ? best_within : best)->threshold;
}

std::vector<double> ThresholdRange(double first, double last, double step) {
  if (!(step > 0) || last < first) Fail(ErrorKind::kInvalid, "thresholds", "empty range");
  std::vector<double> out;
  for (int i = 0;; ++i) {
    const double t = std::round((first + i * step) * 1e9) / 1e9;
    if (t > last + 1e-12) break;
    out.push_back(t);
  }
  return out;
}

}  // namespace eta
