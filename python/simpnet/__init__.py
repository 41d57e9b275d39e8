"""SIMPNet: spatial-informed motion planning for robot arms, on a C++ core.

The core (kinematics, collision checking, planners) lives in the private extension
``simpnet._core``; this package re-exports its public names one by one.
"""

from simpnet._core import (
    CollisionChecker,
    Robot,
    __version__,
    data_dirs,
    ik,
    ik_solutions,
    interpolate_path,
    path_cost,
    path_length,
    segment_steps,
    shortcut_path,
    simplify_path,
    wrap_angle,
)
from simpnet.planning import PLANNERS, plan
from simpnet.pose_goals import Pose
from simpnet.scene import Scene
from simpnet.trajectory import Trajectory
from simpnet import io, planners, workspaces

__all__ = [
    "CollisionChecker",
    "PLANNERS",
    "Pose",
    "Robot",
    "Scene",
    "Trajectory",
    "__version__",
    "data_dirs",
    "ik",
    "ik_solutions",
    "interpolate_path",
    "path_cost",
    "path_length",
    "plan",
    "simplify_path",
    "segment_steps",
    "shortcut_path",
    "wrap_angle",
]
