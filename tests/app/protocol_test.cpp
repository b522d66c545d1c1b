// The revised protocol through `eta`, as a user runs it (docs/method.md §8): a table over two
// seeds reports mean ± std, the oracle row labelled as a diagnostic, per-object truth counts and
// the one-line JSON summary; the headless demo runs the method and writes its report and pictures.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/files.hpp"
#include "tests/app/eta_command.hpp"

namespace eta {
namespace {
namespace fs = std::filesystem;

std::string LastLine(const std::string& text) {
  std::istringstream lines(text);
  std::string line, last;
  while (std::getline(lines, line))
    if (!line.empty()) last = line;
  return last;
}

TEST(Protocol, TableOverTwoSeedsWithTheOracleRowAndTheJsonLine) {
  const fs::path root = app_test::FreshTempFolder("eta_protocol_table");
  const fs::path out = root / "table";
  const fs::path log = root / "table.log";
  ASSERT_EQ(app_test::RunEta("bench table --setting cross-domain --objects 2 --seed 0-1 "
                             "--methods baseline,finetune-gt,eta-multi,eta-oracle "
                             "--finetune-views 1 --finetune-round-steps 5 --finetune-max-steps 10 "
                             "--no-progress --json --out '" +
                                 out.string() + "'",
                             log),
            0)
      << ReadFile(log);
  const std::string output = ReadFile(log);
  const auto summary = nlohmann::json::parse(LastLine(output));
  for (const char* method : {"baseline", "finetune-gt", "eta-multi", "eta-oracle (diagnostic)"}) {
    SCOPED_TRACE(method);
    const auto& row = summary.at("cross-domain").at(method);
    for (const char* key : {"accuracy", "accuracy_std", "success", "decided", "ee"})
      EXPECT_TRUE(row.contains(key)) << row.dump();
    EXPECT_EQ(row.at("seeds").get<int>(), 2);
    EXPECT_GE(row.at("accuracy").get<double>(), 0.0);
    EXPECT_LE(row.at("accuracy").get<double>(), 1.0);
  }
  EXPECT_DOUBLE_EQ(summary.at("cross-domain").at("baseline").at("decided").get<double>(), 1.0);
  const std::string tables = ReadFile(out / "tables.md");
  EXPECT_NE(tables.find("eta-oracle (diagnostic)"), std::string::npos) << tables;
  EXPECT_NE(tables.find(" ± "), std::string::npos) << tables;  // two seeds: a spread
  EXPECT_NE(tables.find("top-1 before adapting"), std::string::npos) << tables;
  // Every object's first evaluation view holds truth rectangles.
  std::istringstream csv(ReadFile(out / "objects.csv"));
  std::string header, line;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    std::vector<std::string> cells;
    std::stringstream cell_stream(line);
    for (std::string cell; std::getline(cell_stream, cell, ',');) cells.push_back(cell);
    ASSERT_GT(cells.size(), 8u) << line;
    EXPECT_EQ(cells[4], "1") << line;           // eval_views (t1)
    EXPECT_GT(std::stoi(cells[8]), 0) << line;  // truth_rectangles
  }
  EXPECT_EQ(rows, 4 * 2 * 2);  // methods x seeds x objects
  fs::remove_all(root);
}

TEST(Protocol, DemoRunsTheMethodAndWritesItsReport) {
  const fs::path root = app_test::FreshTempFolder("eta_protocol_demo");
  const fs::path out = root / "demo";
  const fs::path log = root / "demo.log";
  ASSERT_EQ(app_test::RunEta("demo --objects comb,knife,comb --out '" + out.string() + "'", log), 0)
      << ReadFile(log);
  const std::string report = ReadFile(out / "report.md");
  EXPECT_NE(report.find("| 3 | comb |"), std::string::npos) << report;
  EXPECT_NE(report.find("before → after"), std::string::npos) << report;
  EXPECT_TRUE(fs::is_regular_file(out / "overview.png"));
  int pictures = 0;
  for (const auto& entry : fs::directory_iterator(out / "objects"))
    pictures += entry.path().extension() == ".png" ? 1 : 0;
  EXPECT_GE(pictures, 6);  // per object the decided (or last) view and the t1 top-1 picture
  const auto json = nlohmann::json::parse(ReadFile(out / "report.json"));
  ASSERT_EQ(json.at("objects").size(), 3u);
  // The revisit queries a pool that holds the earlier objects' entries (when they decided).
  EXPECT_TRUE(json.at("objects")[2].at("retrieval").at("queried").get<bool>());
  fs::remove_all(root);
}

}  // namespace
}  // namespace eta
