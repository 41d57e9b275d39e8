#pragma once
// Umbrella header: everything a C++ application needs from libsimpnet_core.
#include "simpnet/collision_checker.h"
#include "simpnet/motion.h"
#include "simpnet/plan_result.h"
#include "simpnet/resources.h"
#include "simpnet/robot.h"
#include "simpnet/scene.h"
#include "simpnet/types.h"
