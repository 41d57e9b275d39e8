#pragma once
// The native sampler backend: the project's own architectures (SIMPNet with the concat or the
// tokens obstacle encoder, RelaxedFK-SIMPNet, MPNet, KG-Planner) run in float32 inside the core,
// from the weights file `simpnet export` writes beside the TorchScript file (docs/native_format.md).
// No Python, no GIL, no libtorch.
#include <cstdint>
#include <memory>
#include <string>

#include "simpnet/sampler.h"

namespace simpnet {

/// What a native weights file declares (the same fields as the TorchScript file's simpnet.json).
struct NativeModelInfo {
  std::string planner;           ///< simpnet | simpnet-relaxedfk | mpnet | kg-planner
  std::string obstacle_encoder;  ///< concat | tokens (SIMPNet kinds), concat (MPNet), corners (KG)
  FeatureKind feature_kind = FeatureKind::Full;
  std::string robot;             ///< Robot::name() it was trained for; "" = not checked
  int dof = 0;
  int max_obstacles = 0;         ///< box slots of the concat encoder; 0 = any count
  float dropout = 0.0f;          ///< nn.Dropout probability of the trained model
  int parameters = 0;            ///< floats in the file (weights and buffers)
};

/// A sampler file's network evaluated natively: batch B rows in one pass, no allocation per
/// call once a thread has called with a batch at most the largest seen so far.
///
/// Dropout (on by default, the stochastic sampler of SPEC section 4) draws its masks from a
/// generator seeded with SamplerQuery::seed, so the same query and seed give the same output
/// bit for bit (whatever other threads do); the masks differ from torch's (another generator),
/// with the same distribution. With dropout off, the output equals the TorchScript module's in
/// eval mode to float rounding (docs/native_format.md gives the measured bound).
///
/// propose() is thread-safe and lock-free apart from taking a workspace from a small pool.
class NativeSampler : public Sampler {
 public:
  /// Reads a native weights file. Throws FileNotFoundError when it cannot be opened and std::invalid_argument naming `path` and what is wrong for anything
  /// else (wrong magic or version, checksum, truncated, absurd or inconsistent sizes, unknown
  /// architecture, missing or misshapen tensors).
  static std::unique_ptr<NativeSampler> load(const std::string& path, bool dropout = true);
  /// Same from the file's bytes; `source` names it in errors.
  static std::unique_ptr<NativeSampler> from_bytes(const std::string& bytes, bool dropout = true,
                                                   const std::string& source = "native model");
  ~NativeSampler() override;
  NativeSampler(const NativeSampler&) = delete;
  NativeSampler& operator=(const NativeSampler&) = delete;

  const NativeModelInfo& info() const;
  bool dropout() const;
  /// Whether the network has an obstacle encoder (SamplerQuery::encoder_dropout applies); false
  /// for KG-Planner, whose boxes are graph nodes.
  bool has_obstacle_encoder() const;
  FeatureKind feature_kind() const override;
  int max_obstacles() const override;
  /// Throws SamplerError(BadShape) when the query's dof, features or box count do not fit the
  /// model (a concat model takes at most max_obstacles() boxes and pads the rest itself).
  void propose(const SamplerQuery& query, float* out) override;

 private:
  struct Impl;
  explicit NativeSampler(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace simpnet
