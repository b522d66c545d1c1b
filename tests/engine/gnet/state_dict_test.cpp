#include "engine/gnet/state_dict.hpp"

#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>

#include <cstring>

#include "engine/core/files.hpp"
#include "engine/gnet/network.hpp"
#include "tests/engine/gnet/test_support.hpp"

namespace eta {
namespace {

using test::ExpectError;

const std::vector<std::pair<std::string, std::vector<int64_t>>>& GgcnnShapes() {
  static const std::vector<std::pair<std::string, std::vector<int64_t>>> shapes = {
      {"conv1.weight", {32, 1, 9, 9}},        {"conv1.bias", {32}},
      {"conv2.weight", {16, 32, 5, 5}},       {"conv2.bias", {16}},
      {"conv3.weight", {8, 16, 3, 3}},        {"conv3.bias", {8}},
      {"convt1.weight", {8, 8, 3, 3}},        {"convt1.bias", {8}},
      {"convt2.weight", {8, 16, 5, 5}},       {"convt2.bias", {16}},
      {"convt3.weight", {16, 32, 9, 9}},      {"convt3.bias", {32}},
      {"pos_output.weight", {1, 32, 2, 2}},   {"pos_output.bias", {1}},
      {"cos_output.weight", {1, 32, 2, 2}},   {"cos_output.bias", {1}},
      {"sin_output.weight", {1, 32, 2, 2}},   {"sin_output.bias", {1}},
      {"width_output.weight", {1, 32, 2, 2}}, {"width_output.bias", {1}}};
  return shapes;
}

// All records of an archive (names without the archive folder), via libtorch's reader directly.
std::map<std::string, std::string> RawRecords(const std::filesystem::path& path) {
  caffe2::serialize::PyTorchStreamReader reader(path.string());
  std::map<std::string, std::string> records;
  for (const auto& name : reader.getAllRecords()) {
    auto [data, size] = reader.getRecord(name);
    records[name] = std::string(static_cast<const char*>(data.get()), size);
  }
  return records;
}

// Writes records with PyTorchStreamWriter (archive folder "archive", as torch.save on a buffer).
void WriteRawArchive(const std::filesystem::path& path,
                     const std::map<std::string, std::string>& records) {
  std::string bytes;
  {
    caffe2::serialize::PyTorchStreamWriter writer([&](const void* data, size_t size) {
      bytes.append(static_cast<const char*>(data), size);
      return size;
    });
    for (const auto& [name, content] : records) {
      if (name != "version") writer.writeRecord(name, content.data(), content.size());
    }
    writer.writeEndOfFile();
  }
  WriteFileAtomic(path, bytes);
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(StateDict, ReadsTheReferenceArchive) {
  const auto weights = test::ReferenceWeights();
  if (!weights) GTEST_SKIP() << "reference data (ETA_SHARED_DIR) not available";
  const StateDictArchive archive = ReadStateDictArchive(*weights);
  ASSERT_EQ(archive.state.tensors.size(), GgcnnShapes().size());
  int64_t total = 0;
  for (size_t i = 0; i < GgcnnShapes().size(); ++i) {
    EXPECT_EQ(archive.state.tensors[i].name, GgcnnShapes()[i].first);
    EXPECT_EQ(archive.state.tensors[i].shape, GgcnnShapes()[i].second);
    total += archive.state.tensors[i].numel();
  }
  EXPECT_EQ(total, 62420);
  EXPECT_TRUE(archive.extra_records.empty());
  // The values are the raw little-endian float32 storages (keys as the pickle assigns them:
  // conv1.weight -> data/0, convt3.weight -> data/10).
  const auto raw = RawRecords(*weights);
  for (const auto& [name, key] : {std::pair<std::string, std::string>{"conv1.weight", "data/0"},
                                  {"conv1.bias", "data/1"},
                                  {"convt3.weight", "data/10"}}) {
    const NamedTensor* t = archive.state.Find(name);
    ASSERT_NE(t, nullptr);
    ASSERT_EQ(raw.at(key).size(), t->values.size() * 4);
    EXPECT_EQ(std::memcmp(raw.at(key).data(), t->values.data(), raw.at(key).size()), 0) << name;
  }
}

TEST(StateDict, WriteReadRoundTripWithExtraRecords) {
  test::TempDir dir("state_dict");
  StateDict state;
  state.tensors.push_back({"a.weight", {2, 3}, {1, 2, 3, 4, 5, 6}});
  state.tensors.push_back({"a.bias", {2}, {-1.5f, 1e-30f}});
  state.tensors.push_back({"scalar", {}, {42.0f}});
  state.tensors.push_back({"empty", {0, 4}, {}});
  const auto path = dir.path() / "x.pt";
  WriteStateDictArchive(path, state, {{"notes.json", "{\"a\": 1}"}});
  const StateDictArchive back = ReadStateDictArchive(path);
  ASSERT_EQ(back.state.tensors.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(back.state.tensors[i].name, state.tensors[i].name);
    EXPECT_EQ(back.state.tensors[i].shape, state.tensors[i].shape);
    EXPECT_EQ(back.state.tensors[i].values, state.tensors[i].values);
  }
  EXPECT_EQ(back.extra_records.at("notes.json"), "{\"a\": 1}");
  // What we write has the layout torch.save writes: data.pkl, data/<key>, version.
  const auto raw = RawRecords(path);
  EXPECT_TRUE(raw.count("data.pkl") && raw.count("data/0") && raw.count("version"));
}

TEST(StateDict, StridedViewsAreGathered) {
  // A transposed (non-contiguous) tensor over one shared storage, as state dicts may hold.
  std::string pickle = SerializeStateDictPickle({{{"t", {2, 3}, {0, 1, 2, 3, 4, 5}}}});
  // Strides (3, 1) -> (1, 2), sizes (2, 3) -> (3, 2): the transpose of a 2x3 storage.
  pickle = Replace(pickle, std::string("(J\x02\0\0\0J\x03\0\0\0t(J\x03\0\0\0J\x01\0\0\0t", 24),
                   std::string("(J\x03\0\0\0J\x02\0\0\0t(J\x01\0\0\0J\x03\0\0\0t", 24));
  const std::string storage(
      reinterpret_cast<const char*>(std::vector<float>{0, 1, 2, 3, 4, 5}.data()), 24);
  const StateDict state = ParseStateDictPickle(
      pickle, [&](const std::string&) { return storage; }, "test");
  ASSERT_EQ(state.tensors.size(), 1u);
  EXPECT_EQ(state.tensors[0].shape, (std::vector<int64_t>{3, 2}));
  EXPECT_EQ(state.tensors[0].values, (std::vector<float>{0, 3, 1, 4, 2, 5}));
}

class CorruptArchive : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto weights = test::ReferenceWeights();
    if (!weights) GTEST_SKIP() << "reference data (ETA_SHARED_DIR) not available";
    reference_ = *weights;
    records_ = RawRecords(reference_);
  }
  std::filesystem::path Write(const std::map<std::string, std::string>& records) {
    const auto path = dir_.path() / ("edited" + std::to_string(count_++) + ".pt");
    WriteRawArchive(path, records);
    return path;
  }
  test::TempDir dir_{"corrupt_archive"};
  std::filesystem::path reference_;
  std::map<std::string, std::string> records_;
  int count_ = 0;
};

TEST_F(CorruptArchive, UneditedCopyStillLoads) {
  const auto path = Write(records_);
  EXPECT_EQ(ReadStateDictArchive(path).state.tensors.size(), 20u);
  EXPECT_EQ(GraspNetwork::Load(path).ParameterCount(), 62420);
}

TEST_F(CorruptArchive, TruncatedFileIsAParseError) {
  const std::string bytes = ReadFile(reference_);
  const auto path = dir_.path() / "truncated.pt";
  WriteFileAtomic(path, bytes.substr(0, bytes.size() / 2));
  ExpectError([&] { ReadStateDictArchive(path); }, ErrorKind::kParse, {"truncated.pt"});
  WriteFileAtomic(path, "hello");
  ExpectError([&] { ReadStateDictArchive(path); }, ErrorKind::kParse, {"not a zip"});
  WriteFileAtomic(path, std::string("\x80\x02}q\x00.", 6));
  ExpectError([&] { ReadStateDictArchive(path); }, ErrorKind::kUnsupported, {"legacy"});
  ExpectError([&] { ReadStateDictArchive(dir_.path() / "missing.pt"); }, ErrorKind::kNotFound,
              {"missing.pt"});
}

TEST_F(CorruptArchive, TruncatedPickleAndStorage) {
  auto records = records_;
  records["data.pkl"] = records_["data.pkl"].substr(0, 900);
  ExpectError([&] { ReadStateDictArchive(Write(records)); }, ErrorKind::kParse,
              {"truncated pickle"});
  records = records_;
  records["data/0"] = records_["data/0"].substr(0, 1000);
  ExpectError([&] { ReadStateDictArchive(Write(records)); }, ErrorKind::kParse,
              {"'conv1.weight'", "data/0", "1000 bytes"});
  records = records_;
  records.erase("data/4");
  ExpectError([&] { ReadStateDictArchive(Write(records)); }, ErrorKind::kParse, {"data/4"});
}

TEST_F(CorruptArchive, UnexpectedPickleContentIsRefused) {
  auto records = records_;
  records["data.pkl"] =
      Replace(records_["data.pkl"], "collections\nOrderedDict\n", "posix\nsystem\n");
  ExpectError([&] { ReadStateDictArchive(Write(records)); }, ErrorKind::kUnsupported,
              {"posix.system"});
  records["data.pkl"] =
      Replace(records_["data.pkl"], "torch\nFloatStorage\n", "torch\nDoubleStorage\n");
  ExpectError([&] { ReadStateDictArchive(Write(records)); }, ErrorKind::kUnsupported,
              {"'conv1.weight'", "DoubleStorage"});
  // An opcode torch.save never writes (here: a protocol-0 INT line) is refused, not guessed.
  std::string pickle = records_["data.pkl"];
  pickle.insert(2, "I1\n0");
  records["data.pkl"] = pickle;
  ExpectError([&] { ReadStateDictArchive(Write(records)); }, ErrorKind::kUnsupported,
              {"opcode 0x49"});
}

TEST_F(CorruptArchive, WrongNamesAndShapesAreNamed) {
  StateDict state = ReadStateDictArchive(reference_).state;
  auto load_edited = [&](const StateDict& edited) {
    const auto path = dir_.path() / ("state" + std::to_string(count_++) + ".pt");
    WriteStateDictArchive(path, edited);
    return GraspNetwork::Load(path);
  };
  StateDict renamed = state;
  renamed.tensors[1].name = "conv1.bais";
  ExpectError([&] { load_edited(renamed); }, ErrorKind::kInvalid, {"'conv1.bais'", "unexpected"});
  StateDict reshaped = state;
  reshaped.tensors[2].shape = {16, 32, 25};  // conv2.weight, same element count
  ExpectError([&] { load_edited(reshaped); }, ErrorKind::kInvalid,
              {"'conv2.weight'", "[16, 32, 25]", "[16, 32, 5, 5]"});
  StateDict missing = state;
  missing.tensors.pop_back();
  ExpectError([&] { load_edited(missing); }, ErrorKind::kInvalid,
              {"'width_output.bias'", "missing"});
  StateDict wrong_channels = state;
  wrong_channels.tensors[0].shape = {32, 2, 9, 9};  // 2 input channels: not depth, not RGB-D
  wrong_channels.tensors[0].values.resize(32 * 2 * 81);
  ExpectError([&] { load_edited(wrong_channels); }, ErrorKind::kInvalid, {"input channels"});
  StateDict foreign;
  foreign.tensors.push_back({"fc.weight", {2, 2}, {1, 2, 3, 4}});
  ExpectError([&] { load_edited(foreign); }, ErrorKind::kInvalid, {"not a GG-CNN", "fc.weight"});
  StateDict with_nan = state;
  with_nan.tensors[5].values[0] = std::nanf("");
  ExpectError([&] { load_edited(with_nan); }, ErrorKind::kInvalid, {"'conv3.bias'", "NaN"});
}

}  // namespace
}  // namespace eta
