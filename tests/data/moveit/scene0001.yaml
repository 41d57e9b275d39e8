# A moveit_msgs/PlanningScene, written by hand from the message definitions (moveit_msgs
# PlanningScene, PlanningSceneWorld, CollisionObject; shape_msgs SolidPrimitive; geometry_msgs
# Pose), as `rostopic echo` prints it. Planning frame: world (the UR5e's base at the origin).
name: "wall_and_friends"
robot_state:
  joint_state:
    header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: "world"}
    name: [shoulder_pan_joint, shoulder_lift_joint, elbow_joint, wrist_1_joint, wrist_2_joint, wrist_3_joint]
    position: [-1.2, -1.2, 1.2, -1.57, -1.57, 0.0]
    velocity: []
    effort: []
  multi_dof_joint_state: {header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: "world"}, joint_names: [], transforms: [], twist: [], wrench: []}
  attached_collision_objects: []
  is_diff: false
robot_model_name: "ur5e"
fixed_frame_transforms: []
allowed_collision_matrix: {entry_names: [], entry_values: [], default_entry_names: [], default_entry_values: []}
link_padding: []
link_scale: []
object_colors: []
world:
  collision_objects:
    - header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: "world"}
      id: "wall"
      type: {key: "", db: ""}
      primitives:
        - type: 1          # BOX: dimensions [BOX_X, BOX_Y, BOX_Z]
          dimensions: [0.2, 0.1, 0.4]
      primitive_poses:
        - position: {x: -0.6, y: 0.0, z: 0.45}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 1.0}
      meshes: []
      mesh_poses: []
      planes: []
      plane_poses: []
      subframe_names: []
      subframe_poses: []
      operation: 0         # ADD
    - header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: ""}
      # The object pose (yaw 90 deg) composed with the primitive pose (-0.1 m along the object's
      # y, rolled 90 deg about x): centre (0.9, 0.8, 0.3), cylinder axis along world +x.
      pose:
        position: {x: 0.8, y: 0.8, z: 0.3}
        orientation: {x: 0.0, y: 0.0, z: 0.7071067811865476, w: 0.7071067811865476}
      id: "pipe"
      primitives:
        - type: 3          # CYLINDER: dimensions [CYLINDER_HEIGHT, CYLINDER_RADIUS]
          dimensions: [0.5, 0.05]
      primitive_poses:
        - position: {x: 0.0, y: -0.1, z: 0.0}
          orientation: {x: 0.7071067811865476, y: 0.0, z: 0.0, w: 0.7071067811865476}
      operation: 0
    - header: {frame_id: "world"}
      id: "ball"
      primitives:
        - type: 2          # SPHERE: dimensions [SPHERE_RADIUS]
          dimensions: [0.1]
      primitive_poses:
        - position: {x: 0.6, y: -0.8, z: 0.9}
          orientation: {x: 0.0, y: 0.0, z: 0.0, w: 0.0}   # all zero: the identity, as MoveIt reads it
    - header: {frame_id: "world"}
      id: "shelf"
      primitives:
        - {type: 1, dimensions: [0.3, 0.6, 0.02]}
        - {type: 1, dimensions: [0.3, 0.6, 0.02]}
      primitive_poses:
        - {position: {x: 0.7, y: 0.0, z: 0.2}, orientation: {x: 0, y: 0, z: 0, w: 1}}
        - {position: {x: 0.7, y: 0.0, z: 0.5}, orientation: {x: 0, y: 0, z: 0, w: 1}}
  octomap:
    header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: "world"}
    origin: {position: {x: 0, y: 0, z: 0}, orientation: {x: 0, y: 0, z: 0, w: 1}}
    octomap: {header: {seq: 0, stamp: {secs: 0, nsecs: 0}, frame_id: ""}, binary: false, id: "", resolution: 0.0, data: []}
is_diff: false
