// eta bench adapt: the costs of knowledge and adaptation on this machine —
//   adapt_ms          median over objects of one object's GNet adaptation (pseudo-labels -> target
//                     maps -> Smooth L1 steps -> rollback check), from real episodes;
//   retrieval_ms_100k median of one exact top-1 query against a 100 000-entry pool;
//   encode_ms         median of one first-view encoding (crop, resize, ResNet forward);
//   pool_load_ms      loading a --gnet-pool entry pool (default 1000) whose entries each carry an
//                     adapted GNet, from a file (gnet_entry_bytes: one entry's weights).
#include <unistd.h>
#include <algorithm>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "app/commands.hpp"
#include "app/run_options.hpp"
#include "app/scene_options.hpp"
#include "engine/core/error.hpp"
#include "engine/gnet/network.hpp"
#include "engine/knowledge/knowledge_pool.hpp"
#include "sim/gl/context.hpp"

namespace eta::app {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

int RunBenchAdapt(Args& args) {
  const auto catalogue = LoadCatalogue(args);
  const int object_count = args.Int("--objects", 6);
  const int pool_size = args.Int("--pool", 100000);
  const int queries = args.Int("--queries", 50);
  const int gnet_pool_size = args.Int("--gnet-pool", 1000);
  // The replayed source samples every adaptation step mixes in, as in the benchmarks (generated
  // once into this folder); without it the adaptation runs on its pseudo-labels alone.
  const auto replay_cache = args.Value("--cache");
  ContinualOptions options = ReadContinualOptions(args);
  const bool json = args.Flag("--json");
  args.Finish();
  if (object_count < 1 || pool_size < 1 || queries < 1 || gnet_pool_size < 1) {
    Fail(ErrorKind::kInvalid, args.command(),
         "--objects, --pool, --gnet-pool and --queries must be >= 1");
  }
  auto& s = options.settings;
  s.evaluate = false;
  s.adapt.enabled = true;
  auto encoder = sim::LoadEncoderFor(s.use_knowledge, options.encoder);
  const int dim = encoder ? encoder->embedding_dim() : 512;

  // Encoder: median of single encodings of a camera-sized image with an object mask (an object
  // encoder's two crops and their warps included).
  std::vector<double> encode_ms;
  if (encoder) {
    cv::Mat image(480, 640, CV_8UC3);
    cv::randu(image, 0, 255);
    cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
    cv::ellipse(mask, {320, 240}, {70, 25}, 30, 0, 360, cv::Scalar(255), cv::FILLED);
    encoder->Encode(image, mask);  // warm-up
    for (int i = 0; i < 30; ++i) {
      const auto t0 = Clock::now();
      encoder->Encode(image, mask);
      encode_ms.push_back(Ms(t0, Clock::now()));
    }
  }

  // Retrieval: random embeddings (non-negative like pooled ReLU features), exact check included.
  KnowledgePool pool(dim);
  pool.Reserve(static_cast<size_t>(pool_size));
  std::mt19937_64 rng(s.seed + 1);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int k = 0; k < pool_size; ++k) {
    KnowledgeEntry e;
    e.embedding.resize(static_cast<size_t>(dim));
    for (auto& v : e.embedding) v = unit(rng);
    e.best_group = k % 4;
    e.object = std::string("random_").append(std::to_string(k));
    pool.Add(std::move(e));
  }
  std::vector<double> retrieval_ms;
  int exact = 0;
  for (int q = 0; q < queries; ++q) {
    std::vector<float> query(static_cast<size_t>(dim));
    for (auto& v : query) v = unit(rng);
    const auto t0 = Clock::now();
    const Retrieval hit = pool.Query(query);
    retrieval_ms.push_back(Ms(t0, Clock::now()));
    const Retrieval reference = pool.QueryBruteForce(query);
    exact += (hit.index == reference.index && hit.similarity == reference.similarity) ? 1 : 0;
  }

  // Adaptation on real episodes of the first target objects (knowledge on when an encoder is
  // given, so the episodes are the ones `eta run` produces).
  std::vector<std::string> objects;
  for (const auto& entry : catalogue.InSet(sim::ObjectSet::kTarget)) {
    if (static_cast<int>(objects.size()) < object_count) objects.push_back(entry.name);
  }
  auto context = sim::CreateHeadlessContext();
  sim::MeshLibrary meshes;
  sim::ContinualRunner runner(catalogue, meshes, sim::LoadDetectorOrFail(options.weights),
                              std::move(encoder), s);
  size_t replay_samples = 0;
  if (replay_cache) {
    auto source = sim::LoadSourceSamples(catalogue, meshes, *replay_cache,
                                         runner.detector().network().info().input_channels);
    replay_samples = source.replay.size();
    runner.SetReplaySamples(std::move(source.replay));
  }
  std::vector<double> adapt_ms, consolidate_ms;
  int rolled_back = 0;
  for (const auto& name : objects) {
    const sim::ObjectEpisode r = runner.RunObject(name);
    if (r.adapt.attempted) {
      // One object's whole cost: its own update and the consolidation of the base after it.
      adapt_ms.push_back(r.adapt.ms + r.consolidation.ms);
      consolidate_ms.push_back(r.consolidation.ms);
      rolled_back += r.adapt.rolled_back ? 1 : 0;
    }
    if (!json) {
      std::printf(
          "  %-14s adapt %s %.1f ms + consolidation %.1f ms (%d views, %d labels, L_act %.4f -> "
          "%.4f)%s\n",
          name.c_str(), r.adapt.attempted ? "" : "skipped:", r.adapt.ms, r.consolidation.ms,
          r.adapt.views, r.adapt.labels, r.adapt.loss_before, r.adapt.loss_after,
          r.adapt.rolled_back ? " rolled back" : "");
    }
  }

  // A pool whose entries each carry an adapted GNet (the pool mode): bytes and load time.
  const auto gnet =
      std::make_shared<const StateDict>(runner.detector().network().ExportStateDict());
  KnowledgePool gnet_pool(dim);
  for (int k = 0; k < gnet_pool_size; ++k) {
    KnowledgeEntry e;
    e.embedding.resize(static_cast<size_t>(dim));
    for (auto& v : e.embedding) v = unit(rng);
    e.object = std::string("object_").append(std::to_string(k));
    e.gnet = gnet;
    gnet_pool.Add(std::move(e));
  }
  const auto pool_file = std::filesystem::temp_directory_path() /
                         ("eta_bench_pool_" + std::to_string(::getpid()) + ".etapool");
  gnet_pool.Save(pool_file);
  const auto pool_bytes = std::filesystem::file_size(pool_file);
  const auto t_load = Clock::now();
  const KnowledgePool loaded = KnowledgePool::Load(pool_file);
  const double pool_load_ms = Ms(t_load, Clock::now());
  std::filesystem::remove(pool_file);
  int64_t gnet_values = 0;
  for (const auto& t : gnet->tensors) gnet_values += t.numel();
  const int64_t gnet_entry_bytes = gnet_values * static_cast<int64_t>(sizeof(float));
  const nlohmann::json result = {
      {"adapt_ms", Median(adapt_ms)},
      {"consolidate_ms", Median(consolidate_ms)},
      {"adapt_mode", ToString(s.adapt.mode)},
      {"adapt_replay_per_step", replay_samples > 0 ? s.adapt.replay_samples : 0},
      {"adapt_label_views", ToString(s.adapt.label_views)},
      {"gnet_entry_bytes", gnet_entry_bytes},
      {"pool_entries_with_gnet", loaded.entries_with_gnet()},
      {"pool_file_bytes", pool_bytes},
      {"pool_load_ms", pool_load_ms},
      {"adapt_objects", adapt_ms.size()},
      {"adapt_rolled_back", rolled_back},
      {"adapt_steps", s.adapt.steps},
      {"adapt_views", ToString(s.adapt.views)},
      {"retrieval_ms_100k",
       pool_size == 100000 ? nlohmann::json(Median(retrieval_ms)) : nlohmann::json(nullptr)},
      {"retrieval_ms", Median(retrieval_ms)},
      {"retrieval_pool", pool_size},
      {"retrieval_dim", dim},
      {"retrieval_exact", exact},
      {"retrieval_queries", queries},
      {"encode_ms", Median(encode_ms)},
      {"torch_threads", TorchThreads()}};
  if (!json) {
    std::printf(
        "adapt_ms (median over %zu objects, %d steps, with consolidation) %.1f ms; retrieval %d "
        "x %d: %.3f ms (%d / %d exact); encode %.2f ms; a %zu-entry pool with GNets (%.1f MB, "
        "%lld bytes of weights per entry) loads in %.0f ms\n",
        adapt_ms.size(), s.adapt.steps, Median(adapt_ms), pool_size, dim, Median(retrieval_ms),
        exact, queries, Median(encode_ms), loaded.size(), pool_bytes / 1e6,
        static_cast<long long>(gnet_entry_bytes), pool_load_ms);
  }
  std::printf("%s\n", result.dump().c_str());
  return 0;
}

}  // namespace eta::app
