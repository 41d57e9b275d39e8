#pragma once
// Private: the spheres backend's certified-free tables of self-collision link pairs (see
// spheres::FreeTable). Built from the robot's exact primitives with FCL, once per distinct robot
// in a process.
#include <memory>
#include <string>
#include <vector>

#include "simpnet/robot.h"
#include "sphere_kernels.h"

namespace simpnet::detail {

/// Cells per axis of a one-joint and of a two-joint table.
inline constexpr int kFreeTableCells1 = 4096;
inline constexpr int kFreeTableCells2 = 256;
static_assert(spheres::kTurnCells % kFreeTableCells1 == 0 && (kFreeTableCells1 & (kFreeTableCells1 - 1)) == 0 &&
                  spheres::kTurnCells % kFreeTableCells2 == 0 && (kFreeTableCells2 & (kFreeTableCells2 - 1)) == 0,
              "a table's grid is the fine grid of the kernels' lookup, coarsened by a power of two");
/// Distance evaluations one robot's tables may take in all (the UR5e's take about 80,000): a
/// robot of many links, or a hostile URDF, gets tables for its first pairs, and the pairs past the
/// budget are checked by their spheres as without a table.
inline constexpr long kFreeTableBudget = 300000;
/// Clearance (metres) a cell's certificate keeps beyond its Lipschitz bound: above FCL's
/// distance tolerance and the float margins of the sphere tests.
inline constexpr double kFreeTableMargin = 1e-4;

/// The tables of free_tables() without the in-process cache: read from the disk cache
/// (skip_cache_dir(), a file per robot and pair list, checksummed; a missing, truncated or
/// edited file is rebuilt and stored again), else built and stored.
std::vector<spheres::FreeTable> load_or_build_free_tables(const Robot& robot, const std::vector<int>& pair_a,
                                                          const std::vector<int>& pair_b);
/// The disk cache file of those tables ("" when no cache folder can be named).
std::string free_tables_path(const Robot& robot, const std::vector<int>& pair_a, const std::vector<int>& pair_b);

/// Tables for the link pairs (pair_a[k], pair_b[k]) that allow one: revolute joints only
/// between them, no mesh primitive on either link, at most two joints left once a first or last
/// joint that turns a link about an axis its primitives are symmetric about is set aside. Each
/// table's `pair` is its k. Cached per robot geometry and pair list in the process (thread-safe),
/// over load_or_build_free_tables, with their runs and margins indexed (FreeTable::index_runs).
std::shared_ptr<const std::vector<spheres::FreeTable>> free_tables(const Robot& robot,
                                                                   const std::vector<int>& pair_a,
                                                                   const std::vector<int>& pair_b);

}  // namespace simpnet::detail
