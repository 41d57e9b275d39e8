// The native sampler engine (simpnet/native_sampler.h): the shipped models load and answer,
// seeded dropout is reproducible, batches agree with single rows, the loader rejects every kind
// of bad file with std::invalid_argument, a call allocates nothing, and the planner solves with it.
// Parity with TorchScript is tested from Python (tests/python/test_native_sampler.py).
#include <gtest/gtest.h>
#include <simpnet/native_sampler.h>
#include <simpnet/neural_planner.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "complex_workspace.h"
#include "test_support.h"

// Counts operator new calls so a test can assert that propose() allocates nothing. The
// replacement pair is malloc/free, which GCC cannot see through (hence the pragma).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace simpnet {
namespace {

using namespace simpnet::test;
namespace fs = std::filesystem;

const std::vector<std::string> kModels = {"simpnet", "simpnet-simple", "simpnet-complex", "simpnet-relaxedfk-simple",
                                          "simpnet-relaxedfk-complex", "mpnet-simple", "mpnet-complex",
                                          "kg-planner-simple", "kg-planner-complex"};

std::string model_path(const std::string& name) { return std::string(SIMPNET_MODELS_DIR) + "/" + name + ".simpnet"; }

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// zlib's CRC-32, to re-seal files edited by the tests.
std::uint32_t crc32(const std::string& s, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= static_cast<unsigned char>(s[i]);
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}
void put_u32(std::string& s, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}
std::string resealed(std::string s) {
  put_u32(s, s.size() - 4, crc32(s, s.size() - 4));
  return s;
}
// Offset of the u32 after the header's four strings: dof (then max_obstacles, dropout, count).
std::size_t dof_offset(const std::string& s) {
  std::size_t at = 12;
  for (int k = 0; k < 4; ++k) {
    std::uint32_t n = 0;
    std::memcpy(&n, s.data() + at, 4);
    at += 4 + n;
  }
  return at;
}

// Inputs of one query: the complex workspace's 7 network boxes, random states.
struct Inputs {
  int batch, dof = 6, features, obstacles;
  std::vector<float> node_features, q, q_target, boxes;
  std::vector<std::uint8_t> mask;

  Inputs(const NativeSampler& s, int b, unsigned seed = 1) : batch(b), features(feature_count(s.feature_kind())) {
    obstacles = s.max_obstacles() > 0 ? s.max_obstacles() : 7;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    for (int r = 0; r < b; ++r) {
      Config a(dof), g(dof);
      for (int j = 0; j < dof; ++j) a[j] = angle(rng), g[j] = angle(rng);
      std::vector<float> f(static_cast<std::size_t>(dof) * features);
      node_features_into(s.feature_kind(), a, g, f);
      node_features.insert(node_features.end(), f.begin(), f.end());
      for (int j = 0; j < dof; ++j) q.push_back(static_cast<float>(a[j])), q_target.push_back(static_cast<float>(g[j]));
      for (int i = 0; i < obstacles; ++i) {
        const bool real = i < 7;
        const auto& box = bench::kComplexBoxes[2 + (i % 7)];
        for (int c = 0; c < 6; ++c) boxes.push_back(real ? static_cast<float>(box[c]) : 0.0f);
        mask.push_back(real ? 1 : 0);
      }
    }
  }
  static void node_features_into(FeatureKind kind, const Config& a, const Config& g, std::vector<float>& out) {
    if (feature_count(kind) > 0) simpnet::node_features(ur5e(), kind, a.data(), g.data(), out.data());
  }
  SamplerQuery query(std::uint64_t seed) const {
    SamplerQuery q;
    q.batch = batch, q.dof = dof, q.features = features, q.obstacles = obstacles;
    q.node_features = node_features.data(), q.q = this->q.data(), q.q_target = q_target.data();
    q.boxes = boxes.data(), q.mask = mask.data(), q.seed = seed;
    return q;
  }
};

std::vector<float> run(NativeSampler& s, const Inputs& in, std::uint64_t seed, bool encoder_dropout = true) {
  std::vector<float> out(static_cast<std::size_t>(in.batch) * in.dof);
  SamplerQuery q = in.query(seed);
  q.encoder_dropout = encoder_dropout;
  s.propose(q, out.data());
  return out;
}

TEST(NativeSampler, EveryShippedModelLoadsAndProposesAngles) {
  for (const std::string& name : kModels) {
    SCOPED_TRACE(name);
    const auto s = NativeSampler::load(model_path(name));
    EXPECT_EQ(s->info().dof, 6);
    EXPECT_EQ(s->info().robot, "ur5e");
    EXPECT_FLOAT_EQ(s->info().dropout, 0.5f);
    EXPECT_GT(s->info().parameters, 30000);
    const Inputs in(*s, 4);
    for (float v : run(*s, in, 7)) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_LE(std::abs(v), kPi + 1e-6);
    }
  }
}

TEST(NativeSampler, SeededDropoutIsReproducibleAndVaries) {
  for (const std::string& name : kModels) {
    SCOPED_TRACE(name);
    const auto s = NativeSampler::load(model_path(name));
    const Inputs in(*s, 3);
    EXPECT_EQ(run(*s, in, 11), run(*s, in, 11));
    EXPECT_NE(run(*s, in, 11), run(*s, in, 12));
    const auto off = NativeSampler::load(model_path(name), /*dropout=*/false);
    EXPECT_EQ(run(*off, in, 11), run(*off, in, 12));
    EXPECT_NE(run(*off, in, 11), run(*s, in, 11));
  }
}

TEST(NativeSampler, BatchRowsEqualSingleRowCallsWithoutDropout) {
  for (const std::string& name : kModels) {
    SCOPED_TRACE(name);
    const auto s = NativeSampler::load(model_path(name), false);
    const Inputs batch(*s, 9, 5);
    const std::vector<float> all = run(*s, batch, 0);
    for (int r = 0; r < batch.batch; ++r) {
      Inputs one(*s, 1);
      const std::size_t nf = static_cast<std::size_t>(one.dof) * one.features, no = one.obstacles;
      std::copy_n(batch.node_features.begin() + r * nf, nf, one.node_features.begin());
      std::copy_n(batch.q.begin() + r * one.dof, one.dof, one.q.begin());
      std::copy_n(batch.q_target.begin() + r * one.dof, one.dof, one.q_target.begin());
      std::copy_n(batch.boxes.begin() + r * no * 6, no * 6, one.boxes.begin());
      const std::vector<float> single = run(*s, one, 0);
      for (int j = 0; j < one.dof; ++j) EXPECT_NEAR(single[j], all[r * one.dof + j], 1e-5);
    }
  }
}

TEST(NativeSampler, ConcatModelsPadFewerBoxesAndRejectMore) {
  const auto s = NativeSampler::load(model_path("simpnet"), false);
  Inputs in(*s, 1);
  // Fewer slots than max_obstacles, padded by the engine, equals explicit zero padding.
  Inputs fewer = in;
  fewer.obstacles = 5;
  fewer.boxes.resize(5 * 6);
  fewer.mask.resize(5);
  Inputs padded = in;
  for (int i = 5; i < in.obstacles; ++i) {
    padded.mask[i] = 0;
    for (int c = 0; c < 6; ++c) padded.boxes[i * 6 + c] = 0.0f;
  }
  EXPECT_EQ(run(*s, fewer, 0), run(*s, padded, 0));
  Inputs more = in;
  more.obstacles = in.obstacles + 1;
  more.boxes.resize(more.obstacles * 6, 0.1f);
  more.mask.resize(more.obstacles, 1);
  EXPECT_THROW(run(*s, more, 0), SamplerError);
  Inputs wrong = in;
  wrong.dof = 5;
  EXPECT_THROW(run(*s, wrong, 0), SamplerError);
  wrong = in;
  wrong.features = 6;
  EXPECT_THROW(run(*s, wrong, 0), SamplerError);
  wrong = in;
  wrong.batch = 0;
  EXPECT_THROW(run(*s, wrong, 0), SamplerError);
}

TEST(NativeSampler, KgPlannerTakesAnyBoxCountIncludingNone) {
  const auto s = NativeSampler::load(model_path("kg-planner-complex"));
  Inputs in(*s, 2);
  in.obstacles = 0;
  in.boxes.clear();
  in.mask.clear();
  for (float v : run(*s, in, 3)) EXPECT_TRUE(std::isfinite(v));
}

TEST(NativeSampler, ProposeAllocatesNothingOnceWarm) {
  for (const std::string& name : kModels) {
    SCOPED_TRACE(name);
    const auto s = NativeSampler::load(model_path(name));
    const Inputs in(*s, 16);
    std::vector<float> out(16 * 6);
    s->propose(in.query(1), out.data());
    const long before = g_allocations.load();
    for (int i = 0; i < 20; ++i) s->propose(in.query(i), out.data());
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

// encoder_dropout = false: the encoder's output is cached per workspace, keyed by the boxes. With
// dropout off (the encoder deterministic either way) the cached pass must equal the uncached one
// for boxes A, new boxes B, then A again; with dropout on it still samples, reproducibly; warm
// calls allocate nothing; KG-Planner, without an encoder, refuses it.
TEST(NativeSampler, WithoutEncoderDropoutTheEncoderIsCachedPerBoxes) {
  for (const std::string& name : kModels) {
    SCOPED_TRACE(name);
    const auto off = NativeSampler::load(model_path(name), /*dropout=*/false);
    const auto on = NativeSampler::load(model_path(name));
    const Inputs a(*off, 4);
    if (!off->has_obstacle_encoder()) {
      EXPECT_EQ(off->info().planner, "kg-planner");
      EXPECT_THROW(run(*on, a, 1, false), std::invalid_argument);
      continue;
    }
    Inputs b = a;
    for (std::size_t i = 0; i < b.boxes.size(); i += 6) b.boxes[i] += b.mask[i / 6] ? 0.05f : 0.0f;
    for (const Inputs* in : {&a, static_cast<const Inputs*>(&b), &a}) {
      const std::vector<float> cached = run(*off, *in, 0, false), plain = run(*off, *in, 0);
      for (std::size_t k = 0; k < plain.size(); ++k) EXPECT_NEAR(cached[k], plain[k], 1e-5);
    }
    EXPECT_NE(run(*off, a, 0, false), run(*off, b, 0, false));
    EXPECT_EQ(run(*on, a, 11, false), run(*on, a, 11, false));
    EXPECT_NE(run(*on, a, 11, false), run(*on, a, 12, false));
    std::vector<float> out(4 * 6);
    SamplerQuery q = a.query(1);
    q.encoder_dropout = false;
    on->propose(q, out.data());
    const long before = g_allocations.load();
    for (int i = 0; i < 20; ++i) q.seed = i, on->propose(q, out.data());
    EXPECT_EQ(g_allocations.load() - before, 0);
  }
}

TEST(NativeSamplerFile, RejectsBadFilesWithAClearError) {
  const std::string good = read_file(model_path("kg-planner-simple"));
  ASSERT_GT(good.size(), 1000u);
  EXPECT_NO_THROW(NativeSampler::from_bytes(good));
  auto rejects = [](const std::string& bytes, const std::string& words) {
    try {
      NativeSampler::from_bytes(bytes, true, "model 'x'");
      ADD_FAILURE() << "accepted a bad file (" << words << ")";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  rejects("", "wrong magic");
  rejects("PK\x03\x04 not ours", "wrong magic");
  std::string version = good;
  put_u32(version, 8, 2);
  rejects(resealed(version), "version 2");
  for (std::size_t keep : {std::size_t{9}, std::size_t{20}, std::size_t{200}, good.size() / 2, good.size() - 1})
    rejects(good.substr(0, keep), keep < 16 ? "truncated" : "checksum");
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  rejects(flipped, "checksum");
  // Sealed with a valid checksum but inconsistent inside.
  rejects(resealed(good.substr(0, good.size() - 40) + good.substr(good.size() - 4)), "");
  std::string dof = good;
  put_u32(dof, dof_offset(dof), 7);
  rejects(resealed(dof), "shape");
  put_u32(dof, dof_offset(dof), 100000);
  rejects(resealed(dof), "dof 100000");
  std::string count = good;
  put_u32(count, dof_offset(count) + 12, 0x7FFFFFFF);
  rejects(resealed(count), "tensor count");
  // The first tensor's first extent (after its name): absurd, then merely too large.
  std::string extent = good;
  const std::size_t first = dof_offset(extent) + 16;
  std::uint32_t name_len = 0;
  std::memcpy(&name_len, extent.data() + first, 4);
  const std::size_t dim0 = first + 4 + name_len + 4;
  put_u32(extent, dim0, 0xFFFFFFFF);
  rejects(resealed(extent), "extent");
  put_u32(extent, dim0, 1u << 22);
  rejects(resealed(extent), "more than the file holds");
  std::string planner = good;
  planner[16] = 'X';  // "kg-planner" -> "Xg-planner"
  rejects(resealed(planner), "unknown planner");
  EXPECT_THROW(NativeSampler::load("/nonexistent/model.simpnet"), std::runtime_error);
}

TEST(NativeSampler, PlansInTheComplexWorkspace) {
  const Scene scene = bench::complex_workspace();
  const CollisionChecker checker(ur5e(), scene);
  NeuralPlannerOptions o;
  o.seed = 3;
  o.try_direct = false;
  o.time_limit = 20.0;
  RowMatrix boxes(7, 6);
  for (int i = 0; i < 7; ++i)
    for (int c = 0; c < 6; ++c) boxes(i, c) = bench::kComplexBoxes[2 + i][c];
  o.obstacles = boxes;
  const auto s = NativeSampler::load(model_path("simpnet"));
  const Config start = arm(-1.0), goal = arm(1.0);
  ASSERT_TRUE(checker.is_valid(start));
  ASSERT_TRUE(checker.is_valid(goal));
  const PlanResult a = plan_neural(checker, start, goal, *s, o);
  EXPECT_TRUE(a.success());
  EXPECT_GT(a.stats.at("network_calls"), 0);
  const PlanResult b = plan_neural(checker, start, goal, *s, o);
  EXPECT_EQ(a.path, b.path);  // seeded: the same plan
}

}  // namespace
}  // namespace simpnet
