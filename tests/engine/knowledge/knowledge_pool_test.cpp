// Knowledge pool: cosine retrieval with the 0.95 novelty edge, exact top-1 against brute force,
// save/load round trip, and clear errors for corrupt files.
#include "engine/knowledge/knowledge_pool.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/knowledge/encoder.hpp"

namespace eta {
namespace {

KnowledgeEntry Entry(std::vector<float> v, int group, const std::string& name) {
  KnowledgeEntry e;
  e.embedding = std::move(v);
  e.best_group = group;
  e.object = name;
  e.category = "box";
  e.provenance = "test";
  return e;
}

TEST(KnowledgePool, SimilarityExactlyAtThresholdIsAMatch) {
  KnowledgePool pool(5, 0.95);  // an edge a float query can hit exactly
  pool.Add(Entry({1, 0, 0, 0, 0}, 2, "a"));
  pool.Add(Entry({0, 1, 0, 0, 0}, 1, "b"));
  // |(19, 5, 3, 2, 1)| = 20 exactly, so the cosine with e_1 is 19 / 20 = 0.95 to the last bit.
  const Retrieval edge = pool.Query(std::vector<float>{19, 5, 3, 2, 1});
  EXPECT_EQ(edge.index, 0);
  EXPECT_EQ(edge.similarity, 0.95);
  EXPECT_TRUE(edge.matched);
  EXPECT_EQ(edge.similarity, CosineSimilarity({19, 5, 3, 2, 1}, {1, 0, 0, 0, 0}));
  // A hair below: still the same top entry, but a new object.
  const Retrieval below = pool.Query(std::vector<float>{19, 5, 3, 2, 1.01f});
  EXPECT_EQ(below.index, 0);
  EXPECT_LT(below.similarity, 0.95);
  EXPECT_FALSE(below.matched);
  // A hair above.
  const Retrieval above = pool.Query(std::vector<float>{19, 5, 3, 2, 0.99f});
  EXPECT_GT(above.similarity, 0.95);
  EXPECT_TRUE(above.matched);
  // Cosine ignores the scale of the query.
  EXPECT_EQ(pool.Query(std::vector<float>{38, 10, 6, 4, 2}).similarity, 0.95);
}

TEST(KnowledgePool, EmptyPoolMeansNewObject) {
  KnowledgePool pool(3);
  const Retrieval r = pool.Query(std::vector<float>{1, 2, 3});
  EXPECT_FALSE(r.matched);
  EXPECT_EQ(r.index, -1);
}

TEST(KnowledgePool, RejectsBadEntriesAndQueries) {
  KnowledgePool pool(3);
  EXPECT_THROW(pool.Add(Entry({1, 2}, 0, "short")), Error);
  EXPECT_THROW(pool.Add(Entry({0, 0, 0}, 0, "zero")), Error);
  EXPECT_THROW(pool.Add(Entry({1, NAN, 0}, 0, "nan")), Error);
  EXPECT_THROW(pool.Add(Entry({1, 0, 0}, -1, "group")), Error);
  pool.Add(Entry({1, 0, 0}, 0, "ok"));
  EXPECT_THROW(pool.Query(std::vector<float>{0, 0, 0}), Error);
  EXPECT_THROW(pool.Query(std::vector<float>{1, 0}), Error);
}

TEST(KnowledgePool, FastQueryEqualsBruteForceTopOne) {
  constexpr int kDim = 64;
  KnowledgePool pool(kDim);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<std::vector<float>> rows;
  for (int k = 0; k < 5000; ++k) {
    std::vector<float> v(kDim);
    for (auto& x : v) x = unit(rng);
    rows.push_back(v);
    pool.Add(Entry(v, k % 4, std::string("r").append(std::to_string(k))));
  }
  // Exact duplicates and near-duplicates: the lower index wins a tie, near-ties resolve exactly.
  pool.Add(Entry(rows[17], 0, "dup17"));
  std::vector<float> near = rows[42];
  near[3] += 1e-6f;
  pool.Add(Entry(near, 0, "near42"));
  for (int q = 0; q < 200; ++q) {
    std::vector<float> query(kDim);
    if (q < 3) {
      query = q == 0 ? rows[17] : rows[42];
      if (q == 2) query[3] += 5e-7f;
    } else {
      for (auto& x : query) x = unit(rng);
    }
    const Retrieval fast = pool.Query(query);
    const Retrieval slow = pool.QueryBruteForce(query);
    ASSERT_EQ(fast.index, slow.index) << "query " << q;
    ASSERT_EQ(fast.similarity, slow.similarity) << "query " << q;
    ASSERT_EQ(fast.matched, slow.matched);
  }
  EXPECT_EQ(pool.Query(rows[17]).index, 17);
}

std::filesystem::path TempFile(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("eta_pool_test_" + std::to_string(::getpid()) + "_" + name);
}

KnowledgePool SmallPool() {
  KnowledgePool pool(4, 0.9);
  pool.Add(Entry({1, 2, 3, 4}, 3, "mug"));
  pool.Add(Entry({-1, 0.5f, 2, 0}, 1, "comb"));
  pool.Add(Entry({0.25f, 0, 0, 1e-3f}, 0, "knife"));
  return pool;
}

TEST(KnowledgePool, SurvivesSaveLoadRoundTrip) {
  const KnowledgePool pool = SmallPool();
  const auto path = TempFile("round.etapool");
  pool.Save(path);
  const KnowledgePool loaded = KnowledgePool::Load(path);
  std::filesystem::remove(path);
  ASSERT_EQ(loaded.size(), pool.size());
  EXPECT_EQ(loaded.dim(), 4);
  EXPECT_EQ(loaded.novelty_threshold(), 0.9);
  for (size_t k = 0; k < pool.size(); ++k) {
    const auto a = pool.entry(k), b = loaded.entry(k);
    EXPECT_EQ(a.embedding, b.embedding);
    EXPECT_EQ(a.best_group, b.best_group);
    EXPECT_EQ(a.object, b.object);
    EXPECT_EQ(a.category, b.category);
    EXPECT_EQ(a.provenance, b.provenance);
  }
  EXPECT_EQ(loaded.Serialize(), pool.Serialize());
  const std::vector<float> q = {1, 2, 3, 4.5f};
  EXPECT_EQ(loaded.Query(q).similarity, pool.Query(q).similarity);
}

void ExpectError(const std::string& bytes, ErrorKind kind, const std::string& needle) {
  try {
    KnowledgePool::Deserialize(bytes, "pool.etapool");
    ADD_FAILURE() << "no error for a file that should say: " << needle;
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), kind) << error.what();
    EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("pool.etapool"), std::string::npos) << error.what();
  }
}

TEST(KnowledgePool, RejectsCorruptFilesWithClearErrors) {
  const std::string good = SmallPool().Serialize();
  std::string flipped = good;
  flipped[good.size() - 14] ^= 0x5A;  // inside the last entry's embedding
  ExpectError(flipped, ErrorKind::kParse, "corrupt");
  ExpectError(good.substr(0, good.size() - 13), ErrorKind::kParse, "truncated");
  ExpectError(good.substr(0, 20), ErrorKind::kParse, "");
  ExpectError("PK\x03\x04 not a pool", ErrorKind::kParse, "not a knowledge pool file");
  ExpectError("", ErrorKind::kParse, "not a knowledge pool file");
  ExpectError(good + "x", ErrorKind::kParse, "unexpected bytes");
  std::string newer = good;
  newer[8] = 9;  // version field
  ExpectError(newer, ErrorKind::kUnsupported, "newer than this build supports");
  std::string huge = good;
  huge[16] = '\x7f';  // count field
  huge[22] = '\x7f';
  ExpectError(huge, ErrorKind::kParse, "count");
  try {
    KnowledgePool::Load(TempFile("absent.etapool"));
    ADD_FAILURE();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::kNotFound);
  }
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

TEST(KnowledgePool, RefusesEntriesBeyondTheConfiguredLimit) {
  ::setenv("ETA_MAX_POOL_ENTRIES", "2", 1);
  KnowledgePool pool(3);
  pool.Add(Entry({1, 0, 0}, 0, "a"));
  pool.Add(Entry({0, 1, 0}, 1, "b"));
  try {
    pool.Add(Entry({0, 0, 1}, 2, "c"));
    ADD_FAILURE() << "expected Error(kResource)";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kResource) << e.what();
  }
  ::unsetenv("ETA_MAX_POOL_ENTRIES");
  EXPECT_EQ(pool.size(), 2u);
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

std::shared_ptr<const StateDict> TinyGnet(float value, int64_t channels = 1) {
  auto state = std::make_shared<StateDict>();
  state->tensors.push_back({"conv1.weight", {2, channels, 3, 3}, {}});
  state->tensors.back().values.assign(static_cast<size_t>(2 * channels * 9), value);
  state->tensors.push_back({"conv1.bias", {2}, {value, -value}});
  return state;
}

// An older file as the earlier builds wrote it: version 1 has no tensor count after the
// embedding, version 2 a tensor count (0 here) but no decided flag or thumbnail, version 3 those
// (decided, no thumbnail) but no t1 axis.
std::string OldVersionBytes(const std::vector<KnowledgeEntry>& entries, uint32_t dim,
                            uint32_t version = 1) {
  std::string out = "ETAKPOOL";
  const auto put = [&](auto value) {
    out.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  const auto put_string = [&](const std::string& s) {
    put(static_cast<uint32_t>(s.size()));
    out += s;
  };
  put(version);
  put(dim);
  put(static_cast<uint64_t>(entries.size()));
  put(0.95);
  for (const auto& e : entries) {
    put(static_cast<int32_t>(e.best_group));
    put_string(e.object);
    put_string(e.category);
    put_string(e.provenance);
    out.append(reinterpret_cast<const char*>(e.embedding.data()), sizeof(float) * dim);
    if (version >= 2) put(uint32_t{0});
    if (version >= 3) {
      put(uint8_t{1});
      put(uint16_t{0});
      put(uint16_t{0});
    }
  }
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : out) {
    h ^= c;
    h *= 1099511628211ull;
  }
  put(h);
  return out;
}

TEST(KnowledgePool, StoresEachEntrysAdaptedGnetAndRoundTripsIt) {
  KnowledgePool pool(3);
  KnowledgeEntry with = Entry({1, 0, 0}, 1, "comb");
  with.gnet = TinyGnet(0.25f);
  KnowledgeEntry without = Entry({0, 1, 0}, 2, "knife");  // no stored GNet
  pool.Add(without);
  pool.Add(with);  // the GNet entry last: the cut below falls inside its tensors
  EXPECT_EQ(pool.entries_with_gnet(), 1u);
  const KnowledgePool loaded = KnowledgePool::Deserialize(pool.Serialize(), "pool.etapool");
  ASSERT_TRUE(loaded.gnet(1));
  EXPECT_FALSE(loaded.gnet(0));
  EXPECT_EQ(loaded.gnet(1)->tensors.size(), 2u);
  EXPECT_EQ(loaded.gnet(1)->tensors[0].shape, (std::vector<int64_t>{2, 1, 3, 3}));
  EXPECT_EQ(loaded.gnet(1)->tensors[0].values, with.gnet->tensors[0].values);
  EXPECT_EQ(loaded.gnet(1)->tensors[1].values, (std::vector<float>{0.25f, -0.25f}));
  EXPECT_TRUE(loaded.load_note().empty());
  EXPECT_EQ(loaded.Serialize(), pool.Serialize());
  // Cut inside the stored GNet (checksum 8, decided + empty thumbnail 5, axis 8, then 40 bytes of
  // the tensors): refused, naming what was cut.
  const std::string bytes = pool.Serialize();
  ExpectError(bytes.substr(0, bytes.size() - 8 - 8 - 5 - 40), ErrorKind::kParse, "truncated");
}

TEST(KnowledgePool, KeepsWhetherAnEntryDecidedAndItsThumbnail) {
  KnowledgePool pool(3);
  KnowledgeEntry seen = Entry({1, 0, 0}, 1, "apple");
  seen.decided = false;
  seen.thumbnail = cv::Mat(8, 6, CV_8UC3);
  for (int i = 0; i < 8 * 6 * 3; ++i) seen.thumbnail.data[i] = static_cast<uchar>(i);
  pool.Add(seen);
  pool.Add(Entry({0, 1, 0}, 2, "knife"));
  const KnowledgePool loaded = KnowledgePool::Deserialize(pool.Serialize(), "pool.etapool");
  EXPECT_FALSE(loaded.decided(0));
  EXPECT_TRUE(loaded.decided(1));
  ASSERT_EQ(loaded.thumbnail(0).size(), cv::Size(6, 8));
  EXPECT_EQ(cv::norm(loaded.thumbnail(0), seen.thumbnail, cv::NORM_INF), 0.0);
  EXPECT_TRUE(loaded.thumbnail(1).empty());
  // A thumbnail that is not an RGB picture within bounds is refused.
  KnowledgeEntry grey = Entry({0, 0, 1}, 0, "comb");
  grey.thumbnail = cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(pool.Add(grey), Error);
  // A version-2 file (no flag, no picture) loads as decided, with a note.
  const KnowledgePool old =
      KnowledgePool::Deserialize(OldVersionBytes({Entry({1, 0, 0}, 1, "comb")}, 3, 2), "v2");
  EXPECT_TRUE(old.decided(0));
  EXPECT_TRUE(old.thumbnail(0).empty());
  EXPECT_NE(old.load_note().find("version 2"), std::string::npos) << old.load_note();
}

TEST(KnowledgePool, AVersionOneFileLoadsWithANoteAndNoGnets) {
  const std::vector<KnowledgeEntry> entries = {Entry({1, 0, 0}, 1, "comb"),
                                               Entry({0, 0, 1}, 0, "apple")};
  const KnowledgePool loaded =
      KnowledgePool::Deserialize(OldVersionBytes(entries, 3), "old.etapool");
  ASSERT_EQ(loaded.size(), 2u);
  EXPECT_EQ(loaded.object(1), "apple");
  EXPECT_EQ(loaded.entries_with_gnet(), 0u);
  EXPECT_NE(loaded.load_note().find("old.etapool"), std::string::npos) << loaded.load_note();
  EXPECT_NE(loaded.load_note().find("version 1"), std::string::npos) << loaded.load_note();
  // Saved again, it is a current file.
  EXPECT_TRUE(KnowledgePool::Deserialize(loaded.Serialize(), "new").load_note().empty());
}

TEST(KnowledgePool, StoredGnetsOfAnotherNetworkAreRefusedNamingTheEntry) {
  KnowledgePool pool(3);
  pool.Add(Entry({1, 0, 0}, 1, "comb"));
  KnowledgeEntry rgb = Entry({0, 1, 0}, 1, "spoon");
  rgb.gnet = TinyGnet(0.5f, /*channels=*/4);
  pool.Add(rgb);
  pool.CheckGnetsFit(*TinyGnet(0.0f, 4), "the 4-channel network");  // fits
  try {
    pool.CheckGnetsFit(*TinyGnet(0.0f, 1), "the depth-only network");
    ADD_FAILURE() << "a 4-channel GNet passed for a 1-channel network";
  } catch (const Error& error) {
    const std::string what = error.what();
    EXPECT_EQ(error.kind(), ErrorKind::kInvalid);
    EXPECT_NE(what.find("entry 1 ('spoon')"), std::string::npos) << what;
    EXPECT_NE(what.find("[2, 4, 3, 3]"), std::string::npos) << what;
    EXPECT_NE(what.find("[2, 1, 3, 3]"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

TEST(KnowledgePool, TopEntriesComeBestFirstWithTheThresholdAndTiesByIndex) {
  KnowledgePool pool(3, 0.95);
  pool.Add(Entry({1, 0, 0}, 0, "a"));
  pool.Add(Entry({0, 1, 0}, 1, "b"));
  pool.Add(Entry({1, 0.1f, 0}, 2, "c"));
  pool.Add(Entry({2, 0, 0}, 3, "d"));  // the same direction as "a": a tie, "a" first
  const auto top = pool.QueryTop({1, 0, 0}, 3);
  ASSERT_EQ(top.size(), 3u);
  EXPECT_EQ(top[0].index, 0);
  EXPECT_EQ(top[1].index, 3);
  EXPECT_EQ(top[2].index, 2);
  EXPECT_TRUE(top[2].matched);  // cos = 1 / sqrt(1.01) = 0.995
  EXPECT_EQ(top[0].index, pool.Query(std::vector<float>{1, 0, 0}).index);
  const auto all = pool.QueryTop({0, 1, 0}, 10);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].index, 1);
  EXPECT_FALSE(all[1].matched);
  EXPECT_TRUE(pool.QueryTop({0, 0, 0}, 3).empty());
  EXPECT_THROW(pool.QueryTop({1, 0}, 3), Error);
}

}  // namespace
}  // namespace eta

namespace eta {
namespace {

// The t1 axis (the start group's object frame, docs/method.md §4) round-trips, NaN included; a
// version-3 file loads with unknown axes and a note; an infinite axis is refused.
TEST(KnowledgePool, KeepsEachEntrysT1AxisAndLoadsAVersionThreeFileWithout) {
  KnowledgePool pool(3);
  KnowledgeEntry turned = Entry({1, 0, 0}, 1, "comb");
  turned.t1_axis_degrees = -37.5;
  pool.Add(turned);
  pool.Add(Entry({0, 1, 0}, 2, "knife"));  // no mask: unknown
  const KnowledgePool loaded = KnowledgePool::Deserialize(pool.Serialize(), "pool.etapool");
  EXPECT_EQ(loaded.t1_axis_degrees(0), -37.5);
  EXPECT_TRUE(std::isnan(loaded.t1_axis_degrees(1)));
  EXPECT_TRUE(std::isnan(loaded.entry(1).t1_axis_degrees));
  const KnowledgePool old =
      KnowledgePool::Deserialize(OldVersionBytes({Entry({1, 0, 0}, 1, "comb")}, 3, 3), "v3");
  EXPECT_TRUE(std::isnan(old.t1_axis_degrees(0)));
  EXPECT_TRUE(old.decided(0));
  EXPECT_NE(old.load_note().find("version 3"), std::string::npos) << old.load_note();
  EXPECT_NE(old.load_note().find("world frame"), std::string::npos) << old.load_note();
  KnowledgeEntry bad = Entry({0, 0, 1}, 0, "apple");
  bad.t1_axis_degrees = std::numeric_limits<double>::infinity();
  EXPECT_THROW(pool.Add(bad), Error);
}

}  // namespace
}  // namespace eta
