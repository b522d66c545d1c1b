// Knowledge pool: cosine retrieval with the 0.95 novelty edge, exact top-1 against brute force,
// save/load round trip, and clear errors for corrupt files.
#include "engine/knowledge/knowledge_pool.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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
  KnowledgePool pool(5);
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
  flipped[good.size() / 2] ^= 0x5A;  // inside an entry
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
