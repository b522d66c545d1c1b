#pragma once
// Recognition figures of an encoder (docs/method.md §3, "Recognition"), from embeddings alone: a
// sequence shows every object twice, the pool holds every earlier visit, and each visit's top-1
// entry is judged against the novelty threshold. The calibration of the threshold (`eta bench
// recognition`) and the encoder's training curve (`eta train encoder`) both use it. Torch-free.
#include <string>
#include <vector>

namespace eta {

struct RecognitionVisit {
  std::string object, category;
  std::vector<float> embedding;
  // Whether the visit's outcome is counted; an uncounted visit still enters the pool (cross-fitted
  // calibration: only the objects the encoder was not trained on are counted).
  bool counted = true;
};

struct RecognitionPoint {
  double threshold = 0;
  double recognised = 0;     // second visits whose top entry is the same object, >= threshold
  double false_match = 0;    // first visits whose top entry is another object, >= threshold
  double same_category = 0;  // ... another object of the same category
};

// Each visit's top-1 among the earlier visits of its sequence (entry -1 for the first visit).
struct RecognitionTop {
  bool second = false;  // the object's second (or later) appearance
  int entry = -1;
  double similarity = -2.0;
};
std::vector<RecognitionTop> TopMatches(const std::vector<RecognitionVisit>& visits);

// `sequences`: visits in order (an object's second visit is its second appearance). Shares of the
// counted visits over all sequences together. Error(kInvalid) when no counted visit is a second
// visit.
std::vector<RecognitionPoint> RecognitionCurve(
    const std::vector<std::vector<RecognitionVisit>>& sequences,
    const std::vector<double>& thresholds);

// The novelty threshold the curve supports: `preferred` when it reaches recognised >= `recognised`
// and false_match <= `false_match`; otherwise the threshold with the largest recognised -
// false_match among those with false_match <= the limit (the lowest such on ties), else the one
// with the largest recognised - false_match overall.
double ChooseNoveltyThreshold(const std::vector<RecognitionPoint>& curve, double preferred,
                              double recognised, double false_match);

// thresholds first, first + step, ..., <= last (rounded to 1e-9).
std::vector<double> ThresholdRange(double first, double last, double step);

}  // namespace eta
