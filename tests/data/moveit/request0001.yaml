# A moveit_msgs/MotionPlanRequest, written by hand from the message definitions (RobotState,
# sensor_msgs/JointState, Constraints, JointConstraint) for the UR5e in scene0001.yaml: the
# arm swings from one side of the wall to the other (the direct sweep hits the wall).
workspace_parameters:
  header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: "world"}
  min_corner: {x: -1.0, y: -1.0, z: -1.0}
  max_corner: {x: 1.0, y: 1.0, z: 1.0}
start_state:
  joint_state:
    header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: "world"}
    # Not in the robot's order: matched by name.
    name: [elbow_joint, shoulder_pan_joint, shoulder_lift_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
    position: [1.2, -1.2, -1.2, -1.57, -1.57, 0.0]
    velocity: []
    effort: []
  multi_dof_joint_state: {header: {frame_id: "world"}, joint_names: [], transforms: [], twist: [], wrench: []}
  attached_collision_objects: []
  is_diff: false
goal_constraints:
  - name: "goal"
    joint_constraints:
      - {joint_name: shoulder_pan_joint, position: 1.2, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: shoulder_lift_joint, position: -1.2, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: elbow_joint, position: 1.2, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: wrist_1_joint, position: -1.57, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: wrist_2_joint, position: -1.57, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
      - {joint_name: wrist_3_joint, position: 0.3, tolerance_above: 0.001, tolerance_below: 0.001, weight: 1.0}
    position_constraints: []
    orientation_constraints: []
    visibility_constraints: []
path_constraints: {name: "", joint_constraints: [], position_constraints: [], orientation_constraints: [], visibility_constraints: []}
trajectory_constraints: {constraints: []}
planner_id: "RRTConnect"
group_name: "manipulator"
num_planning_attempts: 1
allowed_planning_time: 5.0
max_velocity_scaling_factor: 1.0
max_acceleration_scaling_factor: 1.0
