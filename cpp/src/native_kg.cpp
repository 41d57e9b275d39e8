// KG-Planner (models.KGPlanner) in the native engine.
//
// The module multiplies by a dense normalised adjacency A_hat = D^-1/2 (A + I) D^-1/2 over
// N = 2 dof + 4 n_obs nodes. Its graph is small and regular: the static joint/goal block, and
// every real corner joined to every joint both ways plus a self loop. So per layer
//   joint/goal i: h_i = sum_k s_i A_ik s_k z_k (static block) + [i is a joint] s_i C,
//   corner c:     h_c = s_c^2 z_c + s_c J,
// with s = D^-1/2, C = sum over real corners of s_c z_c and J = sum over joints of s_j z_j
// (two extra rows per sample): O(N) terms instead of O(N^2), the same sums as A_hat z. The terms
// are one sparse matrix (CSR) per call, built once for all layers (native::gather).
#include <algorithm>
#include <cmath>

#include "native_layers.h"

namespace simpnet::native {

namespace {

class KgNetwork : public Network {
 public:
  KgNetwork(TensorSet& t, const NativeModelInfo& info) : dof_(info.dof) {
    norm_ = Normalisation::take(t, dof_, 0);
    for (int i = 0; t.has("layers." + std::to_string(i) + ".weight"); ++i) {
      if (i >= 256) t.fail("KG-Planner: more than 256 layers");
      layers_.push_back(Dense::take(t, "layers." + std::to_string(i), layers_.empty() ? 3 : layers_.back().out));
    }
    if (layers_.empty()) t.fail("KG-Planner: missing tensor 'layers.0.weight'");
    width_ = 3;
    for (const Dense& l : layers_) width_ = std::max(width_, l.out);
    head_ = Dense::take(t, "head", layers_.back().out);
    if (head_.out != 2 * dof_) t.fail("KG-Planner: head must output 2 * dof values");
    const Tensor& s = t.take("static_adjacency", {2 * dof_, 2 * dof_});
    const RowMatrixF adjacency = Eigen::Map<const RowMatrixF>(s.data.data(), 2 * dof_, 2 * dof_);
    static_start_.push_back(0);
    for (int i = 0; i < 2 * dof_; ++i) {
      double degree = 0.0;
      for (int k = 0; k < 2 * dof_; ++k) {
        degree += adjacency(i, k);
        if (adjacency(i, k) != 0.0f) static_col_.push_back(k), static_value_.push_back(adjacency(i, k));
      }
      static_start_.push_back(static_cast<int>(static_col_.size()));
      static_degree_.push_back(static_cast<float>(degree));
    }
    const Tensor& c = t.take("corner_offsets", {4, 3});
    corner_offsets_ = Eigen::Map<const RowMatrixF>(c.data.data(), 4, 3);
  }
  static int nodes(int dof, int obstacles) { return 2 * dof + 4 * obstacles; }
  // CSR sizes: pass 1 (C, J per sample), pass 2 (every node).
  std::size_t first_terms(int obstacles) const { return 4 * static_cast<std::size_t>(obstacles) + dof_; }
  std::size_t second_terms(int obstacles) const {
    return static_col_.size() + dof_ + 8 * static_cast<std::size_t>(obstacles);
  }
  std::size_t workspace_floats(const PassShape& s) const override {
    const std::size_t b = s.batch, nn = nodes(dof_, s.obstacles);
    return Arena::rounded(b * nn * width_) + Arena::rounded((b * nn + 2 * b) * width_) + Arena::rounded(b * nn) * 2 +
           Arena::rounded(b * width_) + Arena::rounded(b * 2 * dof_) +
           Arena::rounded(b * (first_terms(s.obstacles) + second_terms(s.obstacles)));
  }
  std::size_t workspace_ints(const PassShape& s) const override {
    const std::size_t b = s.batch, nn = nodes(dof_, s.obstacles);
    return Arena::rounded(2 * b + 1) + Arena::rounded(b * nn + 1) +
           Arena::rounded(b * (first_terms(s.obstacles) + second_terms(s.obstacles)));
  }

  // The boxes are graph nodes (their top corners), read by the same GCN layers as the joints.
  bool has_encoder() const override { return false; }

  void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, EncoderCache* /*cache*/,
               float* out) const override {
    const int b = q.batch, n = dof_, obs = q.obstacles, nn = nodes(n, obs), j2 = 2 * n;
    const std::size_t rows = static_cast<std::size_t>(b) * nn;
    float* h = arena.take(rows * width_);
    float* z = arena.take((rows + 2 * b) * width_);  // then C, J of each sample
    float* node_mask = arena.take(rows);
    float* inv_sqrt = arena.take(rows);
    float* pooled = arena.take(static_cast<std::size_t>(b) * width_);
    float* sincos = arena.take(static_cast<std::size_t>(b) * 2 * n);
    float* weight = arena.take(b * (first_terms(obs) + second_terms(obs)));
    int* start1 = arena.take_ints(2 * b + 1);
    int* start2 = arena.take_ints(rows + 1);
    int* col = arena.take_ints(b * (first_terms(obs) + second_terms(obs)));
    const int aux = static_cast<int>(rows);  // row of sample r's C in z: aux + 2r (J: + 1)
    int terms = 0;
    start1[0] = 0;
    for (int r = 0; r < b; ++r) {
      // Nodes [sin, cos, 0] of q and q_target, then 4 normalised top-face corners per real box.
      float* hr = h + static_cast<std::size_t>(r) * nn * 3;
      float* mr = node_mask + static_cast<std::size_t>(r) * nn;
      float* sr = inv_sqrt + static_cast<std::size_t>(r) * nn;
      for (int j = 0; j < n; ++j) {
        const float a = q.q[r * n + j], g = q.q_target[r * n + j];
        float* joint = hr + j * 3;
        float* goal = hr + (n + j) * 3;
        joint[0] = std::sin(a), joint[1] = std::cos(a), joint[2] = 0.0f;
        goal[0] = std::sin(g), goal[1] = std::cos(g), goal[2] = 0.0f;
      }
      float real_corners = 0.0f;
      for (int i = 0; i < j2; ++i) mr[i] = 1.0f;
      for (int o = 0; o < obs; ++o) {
        const float* box = q.boxes + (static_cast<std::size_t>(r) * obs + o) * 6;
        const float real = q.mask[static_cast<std::size_t>(r) * obs + o] != 0 ? 1.0f : 0.0f;
        for (int k = 0; k < 4; ++k) {
          float* corner = hr + (j2 + 4 * o + k) * 3;
          for (int c = 0; c < 3; ++c)
            corner[c] = (box[c] + box[3 + c] * corner_offsets_(k, c) - norm_.corner_mean[c]) / norm_.corner_std[c] * real;
          mr[j2 + 4 * o + k] = real;
          real_corners += real;
        }
      }
      // D^-1/2 of A + I (padding corners: no edges, degree 0 -> 0).
      for (int i = 0; i < nn; ++i) {
        const float degree = i < n ? static_degree_[i] + real_corners : i < j2 ? static_degree_[i] : mr[i] * (n + 1);
        sr[i] = degree > 0.0f ? 1.0f / std::sqrt(std::max(degree, 1e-12f)) : 0.0f;
      }
      // Pass 1: C (real corners) and J (joints) of this sample.
      const int base = r * nn;
      for (int c = j2; c < nn; ++c)
        if (mr[c] != 0.0f) col[terms] = base + c, weight[terms++] = sr[c];
      start1[2 * r + 1] = terms;
      for (int j = 0; j < n; ++j) col[terms] = base + j, weight[terms++] = sr[j];
      start1[2 * r + 2] = terms;
    }
    float* weight2 = weight + terms;
    int* col2 = col + terms;
    terms = 0;
    start2[0] = 0;
    for (int r = 0; r < b; ++r) {
      const int base = r * nn;
      const float* sr = inv_sqrt + static_cast<std::size_t>(r) * nn;
      const bool any_corner = start1[2 * r + 1] > start1[2 * r];
      for (int i = 0; i < j2; ++i) {
        for (int e = static_start_[i]; e < static_start_[i + 1]; ++e) {
          const int k = static_col_[e];
          col2[terms] = base + k, weight2[terms++] = sr[i] * static_value_[e] * sr[k];
        }
        if (i < n && any_corner) col2[terms] = aux + 2 * r, weight2[terms++] = sr[i];
        start2[base + i + 1] = terms;
      }
      for (int c = j2; c < nn; ++c) {
        if (sr[c] != 0.0f) {
          col2[terms] = base + c, weight2[terms++] = sr[c] * sr[c];
          col2[terms] = aux + 2 * r + 1, weight2[terms++] = sr[c];
        }
        start2[base + c + 1] = terms;
      }
    }
    // GCN layers: h = dropout(relu(A_hat (h W^T + b))); after the first, h's ReLU and dropout
    // zeros are skipped by the layer (native::linear's sparse pass).
    int w_in = 3;
    for (std::size_t k = 0; k < layers_.size(); ++k) {
      const Dense& layer = layers_[k];
      layer.apply(static_cast<int>(rows), h, w_in, z, layer.out, k > 0);
      native::gather(2 * b, layer.out, start1, col, weight, z, layer.out, z + rows * layer.out, layer.out);
      native::gather(static_cast<int>(rows), layer.out, start2, col2, weight2, z, layer.out, h, layer.out);
      native::activate(static_cast<int>(rows), layer.out, h, layer.out, nullptr, 0, dropout.rng, dropout.keep);
      w_in = layer.out;
    }
    // Masked mean pooling, head.
    for (int r = 0; r < b; ++r) {
      const float* hr = h + static_cast<std::size_t>(r) * nn * w_in;
      const float* mr = node_mask + static_cast<std::size_t>(r) * nn;
      float* pr = pooled + static_cast<std::size_t>(r) * w_in;
      float count = 0.0f;
      for (int c = 0; c < w_in; ++c) pr[c] = 0.0f;
      for (int i = 0; i < nn; ++i) {
        if (mr[i] == 0.0f) continue;
        count += mr[i];
        for (int c = 0; c < w_in; ++c) pr[c] += hr[i * w_in + c] * mr[i];
      }
      for (int c = 0; c < w_in; ++c) pr[c] /= count;
    }
    head_.apply(b, pooled, w_in, sincos, 2 * n);
    write_angles(b * n, sincos, out);
  }

 private:
  int dof_, width_ = 3;
  Normalisation norm_;
  std::vector<Dense> layers_;
  Dense head_;
  // The static block's nonzeros (CSR) and row sums.
  std::vector<int> static_start_, static_col_;
  std::vector<float> static_value_, static_degree_;
  RowMatrixF corner_offsets_;
};

}  // namespace

std::unique_ptr<Network> make_kg_planner(TensorSet& t, const NativeModelInfo& info) {
  return std::make_unique<KgNetwork>(t, info);
}

}  // namespace simpnet::native
