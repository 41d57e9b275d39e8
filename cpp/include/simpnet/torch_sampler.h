#pragma once
// The libtorch sampler backend: loads a sampler file (docs/sampler_contract.md) in a pure C++
// program. Only in the separate library simpnet_torch (CMake option SIMPNET_WITH_TORCH); the
// Python extension never links libtorch. This header includes no torch header.
#include <memory>
#include <optional>
#include <string>

#include "simpnet/sampler.h"

namespace simpnet {

/// The simpnet.json metadata of a sampler file.
struct SamplerFileMetadata {
  std::string planner;           ///< the planner it was trained for (simpnet.planners)
  FeatureKind feature_kind = FeatureKind::Full;
  int dof = 0;
  std::string robot;             ///< "" = not declared
  std::string obstacle_encoder;  ///< informative
  int max_obstacles = 0;         ///< 0 = any count
};

/// A TorchScript sampler run by libtorch on the CPU. propose() is thread-safe: calls are
/// serialised by one process-wide lock, because each call seeds torch's CPU default generator
/// with SamplerQuery::seed (restoring its state afterwards), as the Python backend does, so the
/// two backends give the same proposals for the same file and seed.
class TorchScriptSampler : public Sampler {
 public:
  /// Loads `path`. `dropout`: unset keeps the training flag the module was saved with, false
  /// calls eval(), true train(). Throws FileNotFoundError, std::invalid_argument for a file that
  /// is not a sampler file (not TorchScript, no or bad simpnet.json).
  explicit TorchScriptSampler(const std::string& path, std::optional<bool> dropout = std::nullopt);
  ~TorchScriptSampler() override;
  TorchScriptSampler(const TorchScriptSampler&) = delete;
  TorchScriptSampler& operator=(const TorchScriptSampler&) = delete;

  const SamplerFileMetadata& metadata() const;
  FeatureKind feature_kind() const override;
  int max_obstacles() const override;
  /// Throws SamplerError for an exception in forward (Exception), output that is not a float
  /// tensor of shape (B, dof) (BadShape); the planner rejects non-finite values itself.
  void propose(const SamplerQuery& query, float* out) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Parses simpnet.json text (throws std::invalid_argument naming `source`).
SamplerFileMetadata parse_sampler_metadata(const std::string& json, const std::string& source);

}  // namespace simpnet
