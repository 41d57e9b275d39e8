"""SIMPNet: spatial-informed motion planning for robot arms, on a C++ core.

The core (kinematics, collision checking, planners) lives in the private extension
``simpnet._core``; this package re-exports its public names one by one.
"""

from simpnet._core import (
    CollisionChecker,
    Robot,
    __version__,
    data_dirs,
    interpolate_path,
    path_cost,
    path_length,
    segment_steps,
    wrap_angle,
)
from simpnet.planning import PLANNERS, plan
from simpnet.scene import Scene
from simpnet import planners, workspaces

__all__ = [
    "CollisionChecker",
    "PLANNERS",
    "Robot",
    "Scene",
    "__version__",
    "data_dirs",
    "interpolate_path",
    "path_cost",
    "path_length",
    "plan",
    "segment_steps",
    "wrap_angle",
]
