#include "engine/knowledge/knowledge_pool.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/error.hpp"
#include "engine/core/files.hpp"
#include "engine/core/limits.hpp"

namespace eta {
namespace {

constexpr char kMagic[8] = {'E', 'T', 'A', 'K', 'P', 'O', 'O', 'L'};
constexpr uint32_t kMaxString = 4096;

uint64_t Fnv1a(std::string_view bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

template <typename T>
void Put(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  out.append(raw, sizeof(T));
}

void PutString(std::string& out, const std::string& s) {
  Put<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out += s;
}

class Reader {
 public:
  Reader(std::string_view bytes, std::string_view where) : bytes_(bytes), where_(where) {}
  template <typename T>
  T Get(const std::string& what) {
    Need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string GetString(const std::string& what) {
    const uint32_t n = Get<uint32_t>(what + " length");
    if (n > kMaxString) {
      Fail(ErrorKind::kParse, where_,
           what + " length " + std::to_string(n) + " exceeds " + std::to_string(kMaxString) +
               " (corrupt file)");
    }
    Need(n, what);
    std::string s(bytes_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  void Bytes(void* out, size_t n, const std::string& what) {
    Need(n, what);
    std::memcpy(out, bytes_.data() + pos_, n);
    pos_ += n;
  }
  void Floats(float* out, size_t n, const std::string& what) {
    Bytes(out, n * sizeof(float), what);
  }
  size_t pos() const { return pos_; }
  [[noreturn]] void Corrupt(const std::string& what) const {
    Fail(ErrorKind::kParse, where_, what + " (corrupt file)");
  }
  void Need(size_t n, const std::string& what) const {
    if (bytes_.size() - pos_ < n) {
      Fail(ErrorKind::kParse, where_,
           "truncated: " + what + " needs " + std::to_string(n) + " bytes at offset " +
               std::to_string(pos_) + ", file has " + std::to_string(bytes_.size()));
    }
  }

 private:
  std::string_view bytes_;
  std::string where_;
  size_t pos_ = 0;
};

// One entry's stored GNet (version >= 2); null when the entry has none.
std::shared_ptr<const StateDict> ReadGnet(Reader& r, const std::string& e) {
  constexpr uint32_t kMaxTensors = 4096, kMaxRank = 8;
  constexpr int64_t kMaxValues = int64_t{1} << 28;
  const uint32_t tensors = r.Get<uint32_t>(e + " gnet tensor count");
  if (tensors == 0) return nullptr;
  if (tensors > kMaxTensors) r.Corrupt(e + " gnet tensor count " + std::to_string(tensors));
  auto state = std::make_shared<StateDict>();
  state->tensors.resize(tensors);
  for (uint32_t i = 0; i < tensors; ++i) {
    NamedTensor& t = state->tensors[i];
    const std::string what = e + " gnet tensor " + std::to_string(i);
    t.name = r.GetString(what + " name");
    const uint32_t rank = r.Get<uint32_t>(what + " rank");
    if (rank > kMaxRank) r.Corrupt(what + " rank " + std::to_string(rank));
    int64_t numel = 1;
    for (uint32_t d = 0; d < rank; ++d) {
      const int64_t size = r.Get<int64_t>(what + " shape");
      if (size < 0 || size > kMaxValues || numel * std::max<int64_t>(size, 1) > kMaxValues)
        r.Corrupt(what + " shape " + std::to_string(size));
      t.shape.push_back(size);
      numel *= size;
    }
    t.values.resize(static_cast<size_t>(numel));
    r.Floats(t.values.data(), t.values.size(), what + " values");
    for (float v : t.values) {
      if (!std::isfinite(v)) r.Corrupt(what + " (" + t.name + ") holds NaN/inf");
    }
  }
  return state;
}

}  // namespace

KnowledgePool::KnowledgePool(int dim, double novelty_threshold)
    : dim_(dim), threshold_(novelty_threshold) {
  if (dim < 1) Fail(ErrorKind::kInvalid, "KnowledgePool", "dimension must be >= 1");
  if (!(novelty_threshold >= -1.0 && novelty_threshold <= 1.0)) {
    Fail(ErrorKind::kInvalid, "KnowledgePool", "novelty threshold must be in [-1, 1]");
  }
}

void KnowledgePool::Reserve(size_t count) {
  matrix_.reserve(count * static_cast<size_t>(dim_));
  norms_.reserve(count);
  inv_norms_.reserve(count);
  groups_.reserve(count);
  objects_.reserve(count);
  categories_.reserve(count);
  provenance_.reserve(count);
  gnets_.reserve(count);
  decided_.reserve(count);
  thumbnails_.reserve(count);
  axes_.reserve(count);
}

void KnowledgePool::Add(KnowledgeEntry entry) {
  CheckPoolEntries(size() + 1, "knowledge pool", CurrentInputLimits());  // ETA_MAX_POOL_ENTRIES
  const std::string where = "knowledge entry '" + entry.object + "'";
  if (static_cast<int>(entry.embedding.size()) != dim_) {
    Fail(ErrorKind::kInvalid, where,
         "embedding has " + std::to_string(entry.embedding.size()) + " values, the pool holds " +
             std::to_string(dim_));
  }
  double sq = 0;
  for (float v : entry.embedding) {
    if (!std::isfinite(v)) Fail(ErrorKind::kInvalid, where, "embedding holds NaN/inf");
    sq += static_cast<double>(v) * v;
  }
  if (sq <= 0) Fail(ErrorKind::kInvalid, where, "embedding is the zero vector (no direction)");
  if (entry.best_group < 0) Fail(ErrorKind::kInvalid, where, "best_group must be >= 0");
  if (!entry.thumbnail.empty() &&
      (entry.thumbnail.type() != CV_8UC3 || entry.thumbnail.cols > kMaxThumbnailSide ||
       entry.thumbnail.rows > kMaxThumbnailSide)) {
    Fail(ErrorKind::kInvalid, where,
         "thumbnail must be CV_8UC3 with sides <= " + std::to_string(kMaxThumbnailSide));
  }
  if (std::isinf(entry.t1_axis_degrees))
    Fail(ErrorKind::kInvalid, where, "t1 axis angle is infinite (NaN means unknown)");
  matrix_.insert(matrix_.end(), entry.embedding.begin(), entry.embedding.end());
  norms_.push_back(std::sqrt(sq));
  inv_norms_.push_back(static_cast<float>(1.0 / std::sqrt(sq)));
  groups_.push_back(entry.best_group);
  objects_.push_back(std::move(entry.object));
  categories_.push_back(std::move(entry.category));
  provenance_.push_back(std::move(entry.provenance));
  gnets_.push_back(std::move(entry.gnet));
  decided_.push_back(entry.decided ? 1 : 0);
  thumbnails_.push_back(entry.thumbnail.clone());  // owned: the caller may reuse its buffer
  axes_.push_back(entry.t1_axis_degrees);
}

size_t KnowledgePool::entries_with_gnet() const {
  size_t n = 0;
  for (const auto& g : gnets_) n += g ? 1 : 0;
  return n;
}

void KnowledgePool::CheckGnetsFit(const StateDict& network, std::string_view what) const {
  for (size_t k = 0; k < size(); ++k) {
    if (!gnets_[k]) continue;
    const std::string entry =
        "knowledge pool entry " + std::to_string(k) + " ('" + objects_[k] + "')";
    const StateDict& stored = *gnets_[k];
    if (stored.tensors.size() != network.tensors.size()) {
      Fail(ErrorKind::kInvalid, entry,
           "its stored GNet has " + std::to_string(stored.tensors.size()) + " parameters, " +
               std::string(what) + " has " + std::to_string(network.tensors.size()) +
               " (another architecture)");
    }
    for (size_t i = 0; i < stored.tensors.size(); ++i) {
      const NamedTensor& a = stored.tensors[i];
      const NamedTensor& b = network.tensors[i];
      if (a.name != b.name || a.shape != b.shape) {
        Fail(ErrorKind::kInvalid, entry,
             "its stored GNet's parameter " + a.name + " " + a.ShapeString() + " does not fit " +
                 std::string(what) + "'s " + b.name + " " + b.ShapeString() +
                 " (another architecture or input channels)");
      }
    }
  }
}

KnowledgeEntry KnowledgePool::entry(size_t index) const {
  KnowledgeEntry e;
  e.embedding.assign(embedding(index), embedding(index) + dim_);
  e.best_group = groups_[index];
  e.object = objects_[index];
  e.category = categories_[index];
  e.provenance = provenance_[index];
  e.gnet = gnets_[index];
  e.decided = decided_[index] != 0;
  e.thumbnail = thumbnails_[index];
  e.t1_axis_degrees = axes_[index];
  return e;
}

Retrieval KnowledgePool::Query(const std::vector<float>& embedding) const {
  if (static_cast<int>(embedding.size()) != dim_) {
    Fail(ErrorKind::kInvalid, "KnowledgePool::Query",
         "query has " + std::to_string(embedding.size()) + " values, the pool holds " +
             std::to_string(dim_));
  }
  return Query(embedding.data());
}

Retrieval KnowledgePool::Query(const float* q) const {
  Retrieval result;
  if (empty()) return result;
  double qsq = 0;
  for (int i = 0; i < dim_; ++i) qsq += static_cast<double>(q[i]) * q[i];
  const double qnorm = std::sqrt(qsq);
  if (!(qnorm > 0) || !std::isfinite(qnorm)) {
    Fail(ErrorKind::kInvalid, "KnowledgePool::Query", "query is zero or not finite");
  }
  const Eigen::Index n = static_cast<Eigen::Index>(size());
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMatrix> v(matrix_.data(), n, dim_);
  const Eigen::Map<const Eigen::VectorXf> qv(q, dim_);
  const Eigen::Map<const Eigen::VectorXf> inv(inv_norms_.data(), n);
  const Eigen::VectorXf scores = (v * (qv * static_cast<float>(1.0 / qnorm))).cwiseProduct(inv);
  Eigen::Index best_float = 0;
  const float max_float = scores.maxCoeff(&best_float);
  // Float error of a unit-vector dot product in D terms is below D * 2^-23 with a wide margin; any
  // row whose exact score could exceed the float maximum lies within this bound of it.
  const float bound = 4.0f * static_cast<float>(dim_ + 8) * 1.2e-7f + 1e-6f;
  for (Eigen::Index k = 0; k < n; ++k) {
    if (scores[k] < max_float - bound) continue;
    const float* row = embedding(static_cast<size_t>(k));
    double dot = 0;
    for (int i = 0; i < dim_; ++i) dot += static_cast<double>(row[i]) * q[i];
    const double s = dot / (norms_[static_cast<size_t>(k)] * qnorm);
    if (result.index < 0 || s > result.similarity) {
      result.index = static_cast<int>(k);
      result.similarity = s;
    }
  }
  (void)best_float;
  result.matched = result.similarity >= threshold_;
  return result;
}

Retrieval KnowledgePool::QueryBruteForce(const std::vector<float>& q) const {
  const std::vector<Retrieval> top = QueryTop(q, 1);
  return top.empty() ? Retrieval{} : top.front();
}

std::vector<Retrieval> KnowledgePool::QueryTop(const std::vector<float>& q, int k) const {
  if (static_cast<int>(q.size()) != dim_) {
    Fail(ErrorKind::kInvalid, "KnowledgePool::QueryTop",
         "query has " + std::to_string(q.size()) + " values, the pool holds " +
             std::to_string(dim_));
  }
  double qsq = 0;
  for (float x : q) qsq += static_cast<double>(x) * x;
  const double qnorm = std::sqrt(qsq);
  std::vector<Retrieval> all;
  if (!(qnorm > 0) || !std::isfinite(qnorm)) return all;
  all.reserve(size());
  for (size_t e = 0; e < size(); ++e) {
    const float* row = embedding(e);
    double dot = 0;
    for (int i = 0; i < dim_; ++i) dot += static_cast<double>(row[i]) * q[static_cast<size_t>(i)];
    Retrieval r;
    r.index = static_cast<int>(e);
    r.similarity = dot / (norms_[e] * qnorm);
    r.matched = r.similarity >= threshold_;
    all.push_back(r);
  }
  const size_t n = std::min(all.size(), static_cast<size_t>(std::max(0, k)));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n), all.end(),
                    [](const Retrieval& a, const Retrieval& b) {
                      return a.similarity != b.similarity ? a.similarity > b.similarity
                                                          : a.index < b.index;
                    });
  all.resize(n);
  return all;
}

std::string KnowledgePool::Serialize() const {
  std::string out(kMagic, sizeof(kMagic));
  Put<uint32_t>(out, kKnowledgePoolVersion);
  Put<uint32_t>(out, static_cast<uint32_t>(dim_));
  Put<uint64_t>(out, size());
  Put<double>(out, threshold_);
  for (size_t k = 0; k < size(); ++k) {
    Put<int32_t>(out, groups_[k]);
    PutString(out, objects_[k]);
    PutString(out, categories_[k]);
    PutString(out, provenance_[k]);
    out.append(reinterpret_cast<const char*>(embedding(k)), sizeof(float) * dim_);
    const StateDict* gnet = gnets_[k].get();
    Put<uint32_t>(out, gnet ? static_cast<uint32_t>(gnet->tensors.size()) : 0u);
    if (gnet) {
      for (const NamedTensor& t : gnet->tensors) {
        PutString(out, t.name);
        Put<uint32_t>(out, static_cast<uint32_t>(t.shape.size()));
        for (int64_t d : t.shape) Put<int64_t>(out, d);
        out.append(reinterpret_cast<const char*>(t.values.data()), sizeof(float) * t.values.size());
      }
    }
    Put<uint8_t>(out, decided_[k]);
    const cv::Mat& thumb = thumbnails_[k];
    Put<uint16_t>(out, static_cast<uint16_t>(thumb.cols));
    Put<uint16_t>(out, static_cast<uint16_t>(thumb.rows));
    if (!thumb.empty()) out.append(reinterpret_cast<const char*>(thumb.data), thumb.total() * 3);
    Put<double>(out, axes_[k]);
  }
  Put<uint64_t>(out, Fnv1a(out));
  return out;
}

KnowledgePool KnowledgePool::Deserialize(std::string_view bytes, std::string_view where_view) {
  const std::string where(where_view);
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) {
    Fail(ErrorKind::kParse, where,
         "not a knowledge pool file (expected the magic bytes \"ETAKPOOL\")");
  }
  Reader r(bytes, where);
  r.Need(sizeof(kMagic), "magic");
  for (size_t i = 0; i < sizeof(kMagic); ++i) r.Get<char>("magic");
  const uint32_t version = r.Get<uint32_t>("version");
  if (version > static_cast<uint32_t>(kKnowledgePoolVersion)) {
    Fail(ErrorKind::kUnsupported, where,
         "knowledge pool version " + std::to_string(version) +
             " is newer than this build supports (" + std::to_string(kKnowledgePoolVersion) + ")");
  }
  if (version < 1) Fail(ErrorKind::kParse, where, "field \"version\" is 0 (corrupt file)");
  const uint32_t dim = r.Get<uint32_t>("dim");
  const uint64_t count = r.Get<uint64_t>("count");
  const double threshold = r.Get<double>("novelty_threshold");
  if (dim < 1 || dim > (1u << 16)) {
    Fail(ErrorKind::kParse, where,
         "field \"dim\" = " + std::to_string(dim) + " is out of [1, 65536] (corrupt file)");
  }
  // A count the file cannot possibly hold is corruption, caught before any allocation.
  const uint64_t min_entry = 4 + 12 + 4ull * dim;
  if (count > bytes.size() / min_entry) {
    Fail(ErrorKind::kParse, where,
         "field \"count\" = " + std::to_string(count) + " entries cannot fit in " +
             std::to_string(bytes.size()) + " bytes (corrupt or truncated file)");
  }
  CheckPoolEntries(count, where, CurrentInputLimits());  // ETA_MAX_POOL_ENTRIES
  if (!(threshold >= -1.0 && threshold <= 1.0)) {
    Fail(ErrorKind::kParse, where, "field \"novelty_threshold\" is not in [-1, 1] (corrupt file)");
  }
  KnowledgePool pool(static_cast<int>(dim), threshold);
  pool.Reserve(count);
  for (uint64_t k = 0; k < count; ++k) {
    const std::string e = "entry " + std::to_string(k);
    KnowledgeEntry entry;
    entry.best_group = r.Get<int32_t>(e + " best_group");
    entry.object = r.GetString(e + " object");
    entry.category = r.GetString(e + " category");
    entry.provenance = r.GetString(e + " provenance");
    entry.embedding.resize(dim);
    r.Floats(entry.embedding.data(), dim, e + " embedding");
    if (version >= 2) entry.gnet = ReadGnet(r, e);
    if (version >= 3) {
      entry.decided = r.Get<uint8_t>(e + " decided") != 0;
      const int width = r.Get<uint16_t>(e + " thumbnail width");
      const int height = r.Get<uint16_t>(e + " thumbnail height");
      if (width > kMaxThumbnailSide || height > kMaxThumbnailSide ||
          (width == 0) != (height == 0)) {
        Fail(ErrorKind::kParse, where,
             e + ": thumbnail " + std::to_string(width) + "x" + std::to_string(height) +
                 " is not within " + std::to_string(kMaxThumbnailSide) + " px (corrupt file)");
      }
      if (width > 0) {
        entry.thumbnail = cv::Mat(height, width, CV_8UC3);
        r.Bytes(entry.thumbnail.data, static_cast<size_t>(width) * height * 3, e + " thumbnail");
      }
    }
    if (version >= 4) entry.t1_axis_degrees = r.Get<double>(e + " t1_axis_degrees");
    try {
      pool.Add(std::move(entry));
    } catch (const Error& error) {
      Fail(ErrorKind::kParse, where, e + ": " + error.what() + " (corrupt file)");
    }
  }
  const size_t body = r.pos();
  const uint64_t stored = r.Get<uint64_t>("checksum");
  if (r.pos() != bytes.size()) {
    Fail(ErrorKind::kParse, where,
         std::to_string(bytes.size() - r.pos()) + " unexpected bytes after the checksum");
  }
  if (stored != Fnv1a(bytes.substr(0, body))) {
    Fail(ErrorKind::kParse, where, "checksum mismatch: the file is corrupt");
  }
  if (version < 2 && count > 0) {
    pool.load_note_ = where + ": knowledge pool version " + std::to_string(version) +
                      " stores no adapted GNet; its " + std::to_string(count) +
                      " entries start their objects from the base network";
  } else if (version < 3 && count > 0) {
    pool.load_note_ = where + ": knowledge pool version " + std::to_string(version) +
                      " stores no thumbnails; its " + std::to_string(count) +
                      " entries count as decided";
  } else if (version < 4 && count > 0) {
    pool.load_note_ = where + ": knowledge pool version " + std::to_string(version) +
                      " stores no t1 axis; its " + std::to_string(count) +
                      " entries' start groups stay in the world frame";
  }
  return pool;
}

void KnowledgePool::Save(const std::filesystem::path& path) const {
  WriteFileAtomic(path, Serialize());
}

KnowledgePool KnowledgePool::Load(const std::filesystem::path& path) {
  return Deserialize(ReadFile(path), path.string());
}

}  // namespace eta
