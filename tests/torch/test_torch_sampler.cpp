// The libtorch backend against the Python backend: the same sampler file and inputs give the
// same proposals (fixtures written by tests/torch/make_fixtures.py through
// simpnet.neural.TorchSampler), and the planner runs on it in a pure C++ program.
// Usage: simpnet_torch_tests FIXTURE_DIR [gtest flags]
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/neural_planner.h>
#include <simpnet/robot.h>
#include <simpnet/torch_sampler.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace simpnet {
namespace {

std::string g_fixtures;

std::string fixture(const std::string& name) { return g_fixtures + "/" + name; }

struct Case {
  int dropout = 0, batch = 0, dof = 0, features = 0, obstacles = 0;
  std::uint64_t seed = 0;
  std::vector<float> node_features, q, q_target, boxes, mask, proposals;
};

std::vector<float> floats(const std::string& line) {
  std::istringstream in(line);
  std::vector<float> out;
  float v;
  while (in >> v) out.push_back(v);
  return out;
}

std::vector<Case> read_cases() {
  std::ifstream in(fixture("proposals.txt"));
  EXPECT_TRUE(in.good()) << "missing " << fixture("proposals.txt");
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("case ", 0) != 0) continue;
    Case c;
    std::istringstream head(line.substr(5));
    head >> c.dropout >> c.seed >> c.batch >> c.dof >> c.features >> c.obstacles;
    std::vector<float>* parts[] = {&c.node_features, &c.q, &c.q_target, &c.boxes, &c.mask, &c.proposals};
    for (auto* part : parts) {
      std::getline(in, line);
      *part = floats(line);
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

SamplerQuery query_of(const Case& c, std::vector<std::uint8_t>& mask) {
  mask.assign(c.mask.begin(), c.mask.end());
  SamplerQuery q;
  q.batch = c.batch;
  q.dof = c.dof;
  q.features = c.features;
  q.obstacles = c.obstacles;
  q.node_features = c.node_features.data();
  q.q = c.q.data();
  q.q_target = c.q_target.data();
  q.boxes = c.boxes.data();
  q.mask = mask.data();
  q.seed = c.seed;
  return q;
}

TEST(TorchSampler, ReadsMetadata) {
  TorchScriptSampler sampler(fixture("small_sampler.pt"));
  EXPECT_EQ(sampler.metadata().planner, "simpnet");
  EXPECT_EQ(sampler.feature_kind(), FeatureKind::Full);
  EXPECT_EQ(sampler.metadata().dof, 6);
  EXPECT_EQ(sampler.metadata().robot, "ur5e");
  EXPECT_EQ(sampler.max_obstacles(), 4);
}

TEST(TorchSampler, SameProposalsAsThePythonBackend) {
  const std::vector<Case> cases = read_cases();
  ASSERT_EQ(cases.size(), 4u);
  TorchScriptSampler eval(fixture("small_sampler.pt"), false);
  TorchScriptSampler train(fixture("small_sampler.pt"), true);
  for (const Case& c : cases) {
    std::vector<std::uint8_t> mask;
    const SamplerQuery q = query_of(c, mask);
    std::vector<float> out(c.batch * c.dof);
    (c.dropout ? train : eval).propose(q, out.data());
    ASSERT_EQ(out.size(), c.proposals.size());
    for (std::size_t i = 0; i < out.size(); ++i)
      EXPECT_NEAR(out[i], c.proposals[i], 1e-5) << "dropout " << c.dropout << " seed " << c.seed << " i " << i;
    // Same seed, same answer; with dropout on another seed changes it.
    std::vector<float> again(out.size());
    (c.dropout ? train : eval).propose(q, again.data());
    EXPECT_EQ(out, again);
    if (c.dropout) {
      SamplerQuery other = q;
      other.seed = c.seed + 1;
      (c.dropout ? train : eval).propose(other, again.data());
      EXPECT_NE(out, again);
    }
  }
}

// encoder_dropout = false: the module's `encoder` submodule alone in eval mode for the call. The
// fixture's module has none (refused by name); the shipped SIMPNet's seeded calls repeat, other
// seeds still differ (dropout elsewhere), they differ from the paper sampler's, and the encoder's
// training flag is restored after each call.
TEST(TorchSampler, EncoderDropoutOffEvaluatesOnlyTheEncoder) {
  TorchScriptSampler small(fixture("small_sampler.pt"), true);
  std::vector<std::uint8_t> mask;
  const std::vector<Case> cases = read_cases();
  SamplerQuery q = query_of(cases[0], mask);
  q.encoder_dropout = false;
  std::vector<float> out(static_cast<std::size_t>(q.batch) * q.dof);
  EXPECT_THROW(small.propose(q, out.data()), std::invalid_argument);

  TorchScriptSampler shipped(g_fixtures + "/../../../models/simpnet.pt", true);
  const int b = 64, dof = 6, f = 16, n = 7;
  std::vector<float> features(b * dof * f, 0.2f), from(b * dof, 0.3f), to(b * dof, -0.5f), boxes(b * n * 6, 0.4f);
  std::vector<std::uint8_t> real(b * n, 1);
  SamplerQuery s;
  s.batch = b, s.dof = dof, s.features = f, s.obstacles = n;
  s.node_features = features.data(), s.q = from.data(), s.q_target = to.data(), s.boxes = boxes.data(), s.mask = real.data();
  auto run = [&](bool encoder_dropout, std::uint64_t seed) {
    std::vector<float> proposals(b * dof);
    s.encoder_dropout = encoder_dropout, s.seed = seed;
    shipped.propose(s, proposals.data());
    return proposals;
  };
  const std::vector<float> paper = run(true, 5), without = run(false, 5);
  EXPECT_EQ(run(false, 5), without);
  EXPECT_NE(run(false, 6), without);
  EXPECT_NE(paper, without);
  EXPECT_EQ(run(true, 5), paper);  // the encoder's flag restored
}

TEST(TorchSampler, BadFiles) {
  EXPECT_THROW(TorchScriptSampler(fixture("nothing.pt")), FileNotFoundError);
  EXPECT_THROW(TorchScriptSampler(fixture("proposals.txt")), std::invalid_argument);
  EXPECT_THROW(parse_sampler_metadata("{\"planner\": \"simpnet\"}", "x"), std::invalid_argument);
  // The planner name is the Python registry's business (d4d540b): the core passes it through and
  // checks what it computes for the sampler, the feature kind and the sizes.
  EXPECT_EQ(parse_sampler_metadata("{\"planner\": \"rrt\", \"feature_kind\": \"full\", \"dof\": 6}", "x").planner,
            "rrt");
  EXPECT_THROW(parse_sampler_metadata("{\"planner\": \"simpnet\", \"feature_kind\": \"fullish\", \"dof\": 6}", "x"),
               std::invalid_argument);
  EXPECT_THROW(parse_sampler_metadata("{\"planner\": \"mpnet\", \"feature_kind\": \"none\", \"dof\": -1}", "x"),
               std::invalid_argument);
  const SamplerFileMetadata m = parse_sampler_metadata(
      "{\"dof\": 7, \"feature_kind\": \"relaxed\", \"format\": \"simpnet.sampler\", "
      "\"planner\": \"simpnet-relaxedfk\", \"version\": 1}", "x");
  EXPECT_EQ(m.dof, 7);
  EXPECT_EQ(m.feature_kind, FeatureKind::Relaxed);
  EXPECT_EQ(m.max_obstacles, 0);
}

TEST(TorchSampler, PlansInAPureCppProgram) {
  const Robot robot = Robot::ur5e();
  Scene scene;
  scene.add_box({-0.62, -0.13, 0.25}, {0.12, 0.12, 0.5});
  const CollisionChecker checker(robot, scene);
  TorchScriptSampler sampler(fixture("small_sampler.pt"));
  Config start(6), goal(6);
  start << -1.0, -1.2, 1.2, -1.57, -1.57, 0.0;
  goal << 1.0, -1.2, 1.2, -1.57, -1.57, 0.0;
  NeuralPlannerOptions options;
  options.seed = 3;
  options.time_limit = 5.0;
  options.max_steps = 50;
  const PlanResult a = plan_neural(checker, start, goal, sampler, options);
  const PlanResult b = plan_neural(checker, start, goal, sampler, options);
  // An untrained network: any clean outcome, a valid path when solved, reproducible by seed.
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.path, b.path);
  EXPECT_EQ(a.stats.at("sampler_error"), 0);
  EXPECT_GE(a.stats.at("network_calls"), 1);
  if (a.success()) {
    EXPECT_TRUE(checker.check_path(a.path, 0.05));
  }
}

// Cost of one libtorch sampler call (batch 1, dropout on, seeded) with the fixture's network.
TEST(TorchSamplerTiming, CallCost) {
  const std::vector<Case> cases = read_cases();
  TorchScriptSampler sampler(fixture("small_sampler.pt"), true);
  std::vector<std::uint8_t> mask;
  const SamplerQuery q = query_of(cases[2], mask);
  std::vector<float> out(6);
  for (int i = 0; i < 200; ++i) sampler.propose(q, out.data());
  const int n = 2000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) sampler.propose(q, out.data());
  const double us = 1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
  RecordProperty("call_us", std::to_string(us));
  std::printf("[ timing ] libtorch sampler call (small fixture network, batch 1): %.1f us\n", us);
}

}  // namespace
}  // namespace simpnet

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FIXTURE_DIR [gtest flags]\n", argv[0]);
    return 2;
  }
  simpnet::g_fixtures = argv[1];
  return RUN_ALL_TESTS();
}
