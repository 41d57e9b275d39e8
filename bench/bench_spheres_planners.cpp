// RRTConnect (plan_classical, 1 s limit, no simplification, resolution 0.05 rad) on the
// collision backends (spheres, cover, fcl), the same queries for each: the SPEC's complex workspace with start/goal
// pairs drawn by the SPEC's query rule (section 6, simpnet.queries.sample_queries: shoulder_lift
// in [-pi, 0], the tool point in the query region over the table; uniform joint states also
// land under the table, a pocket no path leaves), and MotionBenchMaker-like scenes
// (mbm_like_scenes.h), one uniform query per scene.
// Writes median/p90 plan time, solved share and the check counts as JSON.
//   bench_spheres_planners [--queries N] [--out FILE] [--backends spheres,cover,fcl]
#include <simpnet/simpnet.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "complex_workspace.h"
#include "random_config.h"
#include "mbm_like_scenes.h"

namespace {

using simpnet::Config;

struct Query {
  simpnet::Scene scene;
  Config start, goal;
};


/// The SPEC's query rule (simpnet.queries: QUERY_REGION and UR5E_QUERY_SHOULDER_LIFT).
bool spec_query_state(const simpnet::Robot& robot, const Config& q) {
  const Eigen::Vector3d p = robot.ee_position(q);
  return q[1] <= 0.0 && p.x() >= 0.1 && p.x() <= 1.0 && p.y() >= -1.0 && p.y() <= 1.0 &&
         p.z() >= 0.1 && p.z() <= 1.0;
}

/// A start and goal valid under every backend (the cover's valid states are valid under the
/// others) and not joined by a straight free motion; with `spec_rule`, both satisfy
/// spec_query_state.
bool make_query(const simpnet::Robot& robot, const simpnet::Scene& scene, std::mt19937& rng, Query& out,
                bool spec_rule = false) {
  const simpnet::CollisionChecker fcl(robot, scene, "fcl"), cover(robot, scene, "cover");
  auto sample = [&](Config& q) {
    for (int attempt = 0; attempt < 20000; ++attempt) {
      q = simpnet::bench::random_config(rng, robot);
      if (spec_rule && !spec_query_state(robot, q)) continue;
      if (cover.is_valid(q) && fcl.is_valid(q)) return true;
    }
    return false;
  };
  for (int attempt = 0; attempt < 50; ++attempt) {
    Config a, b;
    if (!sample(a) || !sample(b)) return false;
    if (fcl.check_motion(a, b, 0.05)) continue;
    out = {scene, a, b};
    return true;
  }
  return false;
}

struct Summary {
  std::vector<double> times;
  int solved = 0, fcl_invalid_paths = 0;
  double checks = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

Summary run(const simpnet::Robot& robot, const std::vector<Query>& queries, const std::string& backend) {
  Summary s;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const auto& q = queries[i];
    const simpnet::CollisionChecker checker(robot, q.scene, backend);
    const simpnet::CollisionChecker exact(robot, q.scene, "fcl");
    simpnet::ClassicalPlannerOptions options;
    options.time_limit = 1.0;
    options.simplify = false;
    options.seed = static_cast<unsigned>(i + 1);
    options.log_level = "none";
    const auto t0 = std::chrono::steady_clock::now();
    const simpnet::PlanResult result = simpnet::plan_classical(checker, q.start, q.goal, options);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    s.times.push_back(dt);
    if (result.success()) {
      ++s.solved;
      if (!exact.check_path(result.path, 0.05)) ++s.fcl_invalid_paths;
    }
    s.checks += static_cast<double>(checker.counters().state_checks);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int n = 40;
  std::string out_path = "bench_spheres_planners.json";
  std::vector<std::string> backends = {"spheres", "cover", "fcl"};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    if (key == "--queries") n = std::stoi(argv[i + 1]);
    else if (key == "--out") out_path = argv[i + 1];
    else if (key == "--backends") {
      backends.clear();
      std::string list = argv[i + 1];
      for (std::size_t at = 0, end; at <= list.size(); at = end + 1) {
        end = std::min(list.find(',', at), list.size());
        const std::string name = list.substr(at, end - at);
        if (name != "spheres" && name != "cover" && name != "fcl") {
          std::fprintf(stderr, "--backends: expected a comma list of spheres, cover, fcl; got %s\n", argv[i + 1]);
          return 2;
        }
        backends.push_back(name);
      }
    }
    else { std::fprintf(stderr, "unknown option %s\n", argv[i]); return 2; }
  }
  const simpnet::Robot robot = simpnet::Robot::ur5e();
  std::vector<std::pair<std::string, std::vector<Query>>> families(2);
  families[0].first = "complex";
  families[1].first = "mbm_like";
  std::mt19937 rng(99);
  const simpnet::Scene complex = simpnet::bench::complex_workspace();
  for (int i = 0; static_cast<int>(families[0].second.size()) < n && i < 10 * n; ++i) {
    Query q;
    if (make_query(robot, complex, rng, q, true)) families[0].second.push_back(q);
  }
  for (unsigned seed = 1; static_cast<int>(families[1].second.size()) < n && seed < 10u * n; ++seed) {
    Query q;
    if (make_query(robot, simpnet::bench::mbm_like_scene(seed), rng, q)) families[1].second.push_back(q);
  }
  std::ofstream out(out_path);
  out << "{\n  \"planner\": \"rrt-connect\", \"time_limit_s\": 1.0, \"simplify\": false, \"resolution\": 0.05,\n"
      << "  \"results\": [\n";
  bool first = true;
  for (const auto& [family, queries] : families)
    for (const std::string& backend : backends) {
      const Summary s = run(robot, queries, backend);
      char line[512];
      std::snprintf(line, sizeof line,
                    "    %s{\"family\": \"%s\", \"backend\": \"%s\", \"queries\": %zu, \"solved_fraction\": %.4f, "
                    "\"median_ms\": %.4f, \"p90_ms\": %.4f, \"mean_state_checks\": %.1f, \"solutions_invalid_under_fcl\": %d}",
                    first ? "" : ",", family.c_str(), backend.c_str(), queries.size(),
                    queries.empty() ? 0.0 : static_cast<double>(s.solved) / queries.size(),
                    1e3 * quantile(s.times, 0.5), 1e3 * quantile(s.times, 0.9),
                    queries.empty() ? 0.0 : s.checks / queries.size(), s.fcl_invalid_paths);
      out << line << "\n";
      std::printf("%s\n", line);
      first = false;
    }
  out << "  ]\n}\n";
  return 0;
}
