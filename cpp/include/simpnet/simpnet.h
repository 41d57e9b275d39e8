#pragma once
// Umbrella header: everything a C++ application needs from libsimpnet_core.
#include "simpnet/collision_checker.h"
#include "simpnet/motion.h"
#include "simpnet/neural_planner.h"
#include "simpnet/node_features.h"
#include "simpnet/ompl_planner.h"
#include "simpnet/path_ops.h"
#include "simpnet/plan_result.h"
#include "simpnet/resources.h"
#include "simpnet/robot.h"
#include "simpnet/sampler.h"
#include "simpnet/scene.h"
#include "simpnet/types.h"
