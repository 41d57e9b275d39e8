#pragma once
// The one interface the neural planner asks for its next configuration. The tensor contract
// (names, shapes, dtypes, normalisation) is written out in docs/sampler_contract.md.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "simpnet/interrupt.h"
#include "simpnet/node_features.h"

namespace simpnet {

/// Bounds on the sizes a sampler file may declare (every size read from a file is checked
/// against them before anything is allocated): box slots and joints.
constexpr int kMaxSamplerObstacles = 4096;
constexpr int kMaxSamplerDof = 64;

/// One sampler call: a batch of `batch` rows, all float32 except the mask, row-major, owned by
/// the caller and valid for the duration of propose().
struct SamplerQuery {
  int batch = 1;        ///< B: the planner asks for B proposals from the same (or other) inputs
  int dof = 0;          ///< joints
  int features = 0;     ///< F = feature_count(kind) values per node
  int obstacles = 0;    ///< n_obs box slots (real boxes first, then padding)
  const float* node_features = nullptr;  ///< (B, dof, F): node_features(q, q_target)
  const float* q = nullptr;              ///< (B, dof) current state, radians
  const float* q_target = nullptr;       ///< (B, dof) the other chain's head, radians
  const float* boxes = nullptr;          ///< (B, n_obs, 6) [cx, cy, cz, L, W, H], metres
  const std::uint8_t* mask = nullptr;    ///< (B, n_obs) 1 = real box, 0 = padding (zeros)
  /// Seed for this call's randomness (dropout), drawn from the planner's seeded generator: a
  /// backend that seeds its generator with it makes a seeded plan reproducible.
  std::uint64_t seed = 0;
  /// Dropout in the network's obstacle encoder (SPEC section 4: on, as everywhere else). False:
  /// the encoder gives its expected output (no dropout there), the same for every call with the
  /// same boxes, so a backend may compute it once and reuse it (the native engine does, per
  /// workspace); dropout stays on in the rest of the network, which keeps the sampler stochastic
  /// (as MPNet's deterministic encoder and stochastic planning network). A network without an
  /// obstacle encoder (KG-Planner reads its boxes as graph nodes) throws on false.
  bool encoder_dropout = true;
};

/// Why a sampler call produced no usable proposal. Planners turn it into PlanStatus::Failed
/// with stats["sampler_error"] = code() (never a crash).
class SamplerError : public std::runtime_error {
 public:
  enum class Kind { Exception = 1, NonFinite = 2, BadShape = 3 };
  SamplerError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }
  int code() const { return static_cast<int>(kind_); }

 private:
  Kind kind_;
};

/// Proposes the next configuration for each row of a query: out holds B x dof floats, radians.
///
/// Contract: propose() may be called from several planner threads at once, so implementations
/// must be thread-safe (the Python backend serialises on the GIL and its own lock). It throws
/// SamplerError (or any std::exception) when it cannot answer, PlanInterrupted to end the call; the planner also rejects
/// non-finite output itself. feature_kind() and max_obstacles() are fixed for the object's life.
class Sampler {
 public:
  virtual ~Sampler() = default;
  virtual FeatureKind feature_kind() const = 0;
  /// Box slots the module expects (concat encoders have a fixed count): the planner pads with
  /// zero rows and mask 0 up to it. 0 = any count (exactly the scene's boxes are passed).
  virtual int max_obstacles() const { return 0; }
  virtual void propose(const SamplerQuery& query, float* out) = 0;
};

}  // namespace simpnet
