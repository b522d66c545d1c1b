#include "engine/experiment/experiment.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include <nlohmann/json.hpp>
#include "engine/core/error.hpp"
#include "engine/experiment/bar_chart.hpp"
#include "engine/experiment/units.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("eta_experiment_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

UnitResult MakeResult(Method method, uint64_t seed, std::vector<bool> correct) {
  UnitResult r;
  r.unit.method = method;
  r.unit.seed = seed;
  r.unit.objects = static_cast<int>(correct.size());
  for (size_t i = 0; i < correct.size(); ++i) {
    ObjectOutcome o;
    o.object = "object" + std::to_string(i);
    o.eval_views = 1;
    o.correct = correct[i] ? 1 : 0;
    o.correct_before = i == 0 ? 1 : 0;
    o.top1_changed = o.correct != o.correct_before;
    o.rect_correct = correct[i] && i % 2 == 0;  // the executed grasp: a robot-level column
    o.decided = i != 1;
    o.success = i % 2 == 0;
    o.steps = static_cast<int>(i + 1);
    o.ee = 1.0 / o.steps;
    r.objects.push_back(o);
  }
  r.seconds = 1.5 + seed;  // differs between runs; must not reach the CSV
  return r;
}

TEST(Experiment, UnitIdsAreFileSafeAndDistinct) {
  BenchUnit a, b;
  b.value = "4";
  EXPECT_EQ(a.id(), "table_cross-domain_baseline_s0");
  EXPECT_EQ(b.id(), "table_cross-domain_baseline_4_s0");
  b.value = "a/b c";
  EXPECT_EQ(b.id().find('/'), std::string::npos);
}

TEST(Experiment, NamesRoundTripAndUnknownNamesAreRefused) {
  for (Method m : TableMethods()) EXPECT_EQ(ParseMethod(ToString(m), "m"), m);
  EXPECT_EQ(ParseExperimentKind("revisit", "k"), ExperimentKind::kRevisit);
  EXPECT_EQ(ParseDomainSetting("same-domain", "s"), DomainSetting::kSameDomain);
  try {
    ParseMethod("eta-triple", "--methods");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalid);
    EXPECT_NE(std::string(e.what()).find("--methods"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("eta-multi"), std::string::npos) << e.what();
  }
}

TEST(Experiment, AccuracySuccessAndEeFromObjects) {
  const UnitResult r = MakeResult(Method::kBaseline, 0, {true, false, true, true});
  EXPECT_DOUBLE_EQ(r.accuracy(), 0.75);  // the network's top-1, not the executed grasp
  EXPECT_DOUBLE_EQ(r.executed_correct(), 0.5);
  EXPECT_DOUBLE_EQ(r.accuracy_before(), 0.25);
  EXPECT_DOUBLE_EQ(r.transfer(), 0.0);  // objects 2..4 before their own adaptation
  EXPECT_DOUBLE_EQ(r.changed(), 0.5);
  EXPECT_DOUBLE_EQ(r.decided(), 0.75);
  EXPECT_DOUBLE_EQ(r.success(), 0.5);
  EXPECT_NEAR(r.mean_ee(), (1.0 + 0.5 + 1.0 / 3 + 0.25) / 4, 1e-12);
}

TEST(Experiment, AllEvaluationViewsCountOneEach) {
  UnitResult r = MakeResult(Method::kEtaMulti, 0, {true, false});
  r.objects[0].eval_views = 12;
  r.objects[0].correct = 9;
  r.objects[1].eval_views = 12;
  r.objects[1].correct = 3;
  EXPECT_DOUBLE_EQ(r.accuracy(), 0.5);
  EXPECT_THROW(ObjectOutcomeFromJson(nlohmann::json::parse(R"({"object": "a", "eval_views": 1,
      "correct": 2, "rect_correct": false, "success": false})"),
                                     "x"),
               Error);
}

TEST(Experiment, OracleRowIsLabelledAsADiagnosticAndJsonLineHasTheSpread) {
  const std::vector<UnitResult> results = {MakeResult(Method::kBaseline, 0, {true, false}),
                                           MakeResult(Method::kBaseline, 1, {false, false}),
                                           MakeResult(Method::kEtaOracle, 0, {true, true})};
  const std::string md = MarkdownTables(Summarise(results));
  EXPECT_NE(md.find("eta-oracle (diagnostic)"), std::string::npos) << md;
  const auto line = nlohmann::json::parse(JsonSummaryLine(results));
  const auto& baseline = line.at("cross-domain").at("baseline");
  EXPECT_DOUBLE_EQ(baseline.at("accuracy").get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(baseline.at("accuracy_std").get<double>(), 0.25);
  for (const char* key : {"success", "decided", "ee", "seeds"}) EXPECT_TRUE(baseline.contains(key));
  EXPECT_EQ(ParseMethod("eta-oracle", "m"), Method::kEtaOracle);
}

TEST(Experiment, MergedFilesGiveTheSameCsvAsInMemoryResults) {
  const fs::path dir = TempDir("merge");
  std::vector<UnitResult> local = {MakeResult(Method::kEtaMulti, 1, {true, true, false}),
                                   MakeResult(Method::kBaseline, 0, {false, true, false}),
                                   MakeResult(Method::kBaseline, 1, {true, true, false}),
                                   MakeResult(Method::kEtaMulti, 0, {true, false, false})};
  // Written in another order (as shards finish), with different wall times.
  for (size_t i = local.size(); i-- > 0;) {
    UnitResult copy = local[i];
    copy.seconds += 100;
    WriteUnitResult(dir, copy);
  }
  const auto merged = ReadAllUnitResults(dir);
  ASSERT_EQ(merged.size(), 4u);
  EXPECT_EQ(UnitsCsv(merged), UnitsCsv(local));
  EXPECT_EQ(ObjectsCsv(merged), ObjectsCsv(local));
  EXPECT_EQ(SummaryCsv(Summarise(merged)), SummaryCsv(Summarise(local)));
  fs::remove_all(dir);
}

TEST(Experiment, SummaryAveragesSeedsInPaperOrder) {
  const auto rows = Summarise({MakeResult(Method::kEtaMulti, 0, {true, true}),
                               MakeResult(Method::kBaseline, 0, {true, false}),
                               MakeResult(Method::kBaseline, 1, {false, false})});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].method, Method::kBaseline);
  EXPECT_EQ(rows[0].seeds, 2);
  EXPECT_DOUBLE_EQ(rows[0].accuracy_mean, 0.25);
  EXPECT_DOUBLE_EQ(rows[0].accuracy_std, 0.25);
  EXPECT_EQ(rows[1].method, Method::kEtaMulti);
  const std::string md = MarkdownTables(rows);
  EXPECT_NE(md.find("+75.00 pt"), std::string::npos) << md;
  EXPECT_NE(md.find("18.52 %"), std::string::npos) << md;  // the paper's baseline beside ours
}

TEST(Experiment, PerObjectTableShowsTruthAndEachMethodPerObject) {
  std::vector<UnitResult> results = {MakeResult(Method::kBaseline, 0, {true, false}),
                                     MakeResult(Method::kEtaMulti, 0, {false, true})};
  results[0].objects[0].truth_rectangles = 12;
  results[1].objects[0].truth_rectangles = 12;
  const std::string md = PerObjectTable(results);
  EXPECT_NE(md.find("| object0 | 12.0 | 100.00 % | 0.00 % | 100.00 % |"), std::string::npos) << md;
  EXPECT_NE(md.find("| cross-domain object | truth rects in t1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("eta-multi decided"), std::string::npos) << md;
}

TEST(Experiment, MissingUnitIsNulloptCorruptUnitIsAnError) {
  const fs::path dir = TempDir("corrupt");
  BenchUnit unit;
  EXPECT_FALSE(ReadUnitResult(dir, unit).has_value());
  fs::create_directories(dir / "units");
  std::ofstream(UnitResultPath(dir, unit)) << "{\"format\": \"eta-bench-unit\", \"version\": 1, ";
  try {
    ReadUnitResult(dir, unit);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kParse);
    EXPECT_NE(std::string(e.what()).find(unit.id()), std::string::npos) << e.what();
  }
  for (const char* old_or_new : {R"({"format": "eta-bench-unit", "version": 9})",
                                 R"({"format": "eta-bench-unit", "version": 1})"}) {
    std::ofstream(UnitResultPath(dir, unit)) << old_or_new;
    try {
      ReadUnitResult(dir, unit);
      FAIL() << "expected an error for " << old_or_new;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kUnsupported);
    }
  }
  fs::remove_all(dir);
}

TEST(BarChart, DrawsBarsOfTheRightHeightAndRejectsBadShapes) {
  BarChart chart;
  chart.title = "t";
  chart.groups = {"a", "b"};
  chart.series = {"x"};
  chart.values = {{1.0, 0.0}};
  const cv::Mat image = DrawBarChart(chart);
  ASSERT_EQ(image.size(), chart.size);
  // Group a's bar fills the plot from the axis to the top: a pixel half-way up is coloured;
  // group b's is empty there.
  const int mid_y = 50 + (chart.size.height - 50 - 90) / 2;
  const int plot_w = chart.size.width - 95 - 20;
  const cv::Vec3b a = image.at<cv::Vec3b>(mid_y, 95 + plot_w / 4);
  const cv::Vec3b b = image.at<cv::Vec3b>(mid_y, 95 + 3 * plot_w / 4);
  EXPECT_NE(a, cv::Vec3b(255, 255, 255));
  EXPECT_EQ(b, cv::Vec3b(255, 255, 255));
  chart.values = {{1.0}};
  EXPECT_THROW(DrawBarChart(chart), Error);
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

// One visit of an object in a revisit unit: what retrieval returned and how the network did.
ObjectOutcome Visit(const std::string& object, const std::string& category, int visit,
                    const std::string& retrieved, const std::string& retrieved_category,
                    bool matched, bool correct, double ee) {
  ObjectOutcome o;
  o.object = object;
  o.category = category;
  o.visit = visit;
  o.eval_views = 1;
  o.correct = correct ? 1 : 0;
  o.retrieval = matched ? "matched" : "new";
  o.retrieved_object = retrieved;
  o.retrieved_category = retrieved_category;
  o.ee = ee;
  o.decided = ee > 0;
  o.success = correct;
  return o;
}

TEST(Experiment, RevisitCountsRecognitionFalseMatchesAndEachVisit) {
  UnitResult r;
  r.unit.kind = ExperimentKind::kRevisit;
  r.unit.method = Method::kEtaMulti;
  // First visits: comb new; knife matched to the comb (false, same category); apple matched to
  // the knife (false, another category); tape new.
  r.objects = {Visit("comb", "handle", 1, "", "", false, false, 0.25),
               Visit("knife", "handle", 1, "comb", "handle", true, true, 1.0),
               Visit("apple", "round", 1, "knife", "handle", true, false, 0.5),
               Visit("tape", "ring", 1, "apple", "round", false, false, 0.0),
               // Second visits: comb and knife recognised, apple matched to the knife, tape new.
               Visit("comb", "handle", 2, "comb", "handle", true, true, 1.0),
               Visit("knife", "handle", 2, "knife", "handle", true, true, 1.0),
               Visit("apple", "round", 2, "knife", "handle", true, false, 0.5),
               Visit("tape", "ring", 2, "tape", "ring", false, true, 1.0)};
  EXPECT_DOUBLE_EQ(r.recognised(), 0.5);            // comb, knife (tape's similarity fell short)
  EXPECT_DOUBLE_EQ(r.false_match(), 0.5);           // knife -> comb, apple -> knife
  EXPECT_DOUBLE_EQ(r.same_category_match(), 0.25);  // knife -> comb
  EXPECT_DOUBLE_EQ(r.accuracy_at_visit(1), 0.25);
  EXPECT_DOUBLE_EQ(r.accuracy_at_visit(2), 0.75);
  EXPECT_DOUBLE_EQ(r.ee_at_visit(1), 0.4375);
  EXPECT_DOUBLE_EQ(r.ee_at_visit(2), 0.875);
  const auto line = nlohmann::json::parse(JsonSummaryLine({r}));
  const auto& row = line.at("revisit:cross-domain").at("eta-multi");
  EXPECT_DOUBLE_EQ(row.at("recognised").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(row.at("false_match").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(row.at("same_category").get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(row.at("second_accuracy").get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(row.at("second_success").get<double>(), 0.75);
  for (const char* key : {"first_accuracy", "first_ee", "second_ee"})
    EXPECT_TRUE(row.contains(key));
  const std::string md = MarkdownTables(Summarise({r}));
  EXPECT_NE(md.find("| recognised |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 50.00 % | 50.00 % (25.00 %) |"), std::string::npos) << md;
}

}  // namespace
}  // namespace eta
