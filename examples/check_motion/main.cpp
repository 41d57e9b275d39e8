// Loads the shipped UR5e, builds a small workspace, checks two configurations and a motion.
//   check_motion [--print-urdf]   (--print-urdf: print only the URDF path Robot::ur5e() loaded)
#include <simpnet/simpnet.h>

#include <cstring>
#include <iostream>

int main(int argc, char** argv) {
  const bool print_urdf = argc > 1 && std::strcmp(argv[1], "--print-urdf") == 0;
  try {
    const simpnet::Robot robot = simpnet::Robot::ur5e();
    if (print_urdf) {
      std::cout << robot.urdf_path() << "\n";
      return 0;
    }
    std::cout << "simpnet " << simpnet::version() << ", robot '" << robot.name() << "' ("
              << robot.dof() << " joints) from " << robot.urdf_path() << "\n";

    simpnet::Scene scene;
    scene.add_box({0.0, 0.6, -0.075}, {2.0, 1.2, 0.1}, Eigen::Quaterniond::Identity(), "table_left");
    scene.add_box({0.0, -0.6, -0.075}, {2.0, 1.2, 0.1}, Eigen::Quaterniond::Identity(), "table_right");
    scene.add_box({0.4, 0.0, 0.05}, {0.30, 0.17, 0.10}, Eigen::Quaterniond::Identity(), "container");
    const simpnet::CollisionChecker checker(robot, scene);

    simpnet::Config up(6), folded(6), reach(6);
    up << 0.0, -1.5708, 0.0, -1.5708, 0.0, 0.0;    // standing up
    folded << 0.0, -1.0, 3.0, 0.0, 0.0, 0.0;       // elbow folded onto the upper arm
    reach << 1.2, -0.8, 1.0, -1.5708, -1.5708, 0.0;
    std::cout << "up     valid: " << checker.is_valid(up) << "\n"
              << "folded valid: " << checker.is_valid(folded) << "\n"
              << "reach  valid: " << checker.is_valid(reach) << "\n";
    const bool motion = checker.check_motion(up, reach, 0.05);
    std::cout << "motion up -> reach at 0.05 rad: " << (motion ? "free" : "in collision") << "\n"
              << "tool point at reach: " << robot.ee_position(reach).transpose() << "\n";
    const auto counters = checker.counters();
    std::cout << "states checked: " << counters.state_checks
              << ", motions checked: " << counters.motion_checks << "\n";
    // The expected verdicts: a standing arm is free, a folded one hits itself.
    return checker.is_valid(up) && !checker.is_valid(folded) ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "check_motion: " << e.what() << "\n";
    return 2;
  }
}
