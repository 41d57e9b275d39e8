// Plans a hard query with a shipped SIMPNet model on the native engine (no Python, no libtorch):
// the UR5e on the paper's table among the four table objects of the paper's unseen layout.
//   plan_native MODEL.simpnet
#include <simpnet/native_sampler.h>
#include <simpnet/simpnet.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: plan_native MODEL.simpnet\n";
    return 2;
  }
  try {
    const simpnet::Robot robot = simpnet::Robot::ur5e();
    const auto sampler = simpnet::NativeSampler::load(argv[1]);
    const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
    simpnet::Scene scene;
    scene.add_box({0.0, 0.6, -0.075}, {2.0, 1.2, 0.1}, identity, "table_left");
    scene.add_box({0.0, -0.6, -0.075}, {2.0, 1.2, 0.1}, identity, "table_right");
    simpnet::NeuralPlannerOptions options;
    options.seed = 0;
    options.resolution = 0.01;
    // The network sees the table objects, not the furniture (the paper's setting).
    options.obstacles = simpnet::RowMatrix(4, 6);
    *options.obstacles << 0.6, 0.6, 0.05, 0.30, 0.17, 0.10,    // monitor
        0.25, -0.7, 0.09, 0.28, 0.28, 0.18,                    // desktop
        0.25, 0.6, 0.12, 0.28, 0.17, 0.24,                     // screwdriver box
        0.4, 0.0, 0.05, 0.30, 0.17, 0.10;                      // container
    for (Eigen::Index i = 0; i < options.obstacles->rows(); ++i)
      scene.add_box(options.obstacles->row(i).head<3>().transpose(),
                    options.obstacles->row(i).tail<3>().transpose());
    const simpnet::CollisionChecker checker(robot, scene);

    // A hard query: the straight segment between them collides, so the network has to plan.
    simpnet::Config start(6), goal(6);
    start << 0.268, -1.276, -1.425, 0.529, 2.226, -1.623;
    goal << -2.431, -1.284, 2.074, -1.044, -2.129, -1.526;
    if (checker.check_motion(start, goal, options.resolution)) return 1;
    const simpnet::PlanResult r = simpnet::plan_neural(checker, start, goal, *sampler, options);
    std::cout << "native " << sampler->info().planner << " model: " << simpnet::to_string(r.status)
              << " in " << r.planning_time * 1e3 << " ms, " << r.path.rows() << " waypoints, cost "
              << r.cost << ", " << r.stats.at("network_calls") << " network calls\n";
    if (!r.success()) return 1;
    return checker.check_path(r.path, options.resolution) ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "plan_native: " << e.what() << "\n";
    return 2;
  }
}
