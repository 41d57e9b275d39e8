find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core MODULE
  module.cpp
  arrays.cpp
  bind_robot.cpp
  bind_scene.cpp
  bind_checker.cpp
  bind_motion.cpp
  bind_plan_result.cpp
  bind_ompl.cpp
  bind_neural.cpp
  bind_native.cpp
  bind_ik.cpp
)
target_link_libraries(_core PRIVATE simpnet::core)
install(TARGETS _core DESTINATION simpnet)
