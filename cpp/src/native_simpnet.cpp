// SIMPNet / RelaxedFK-SIMPNet (models.SIMPNet) in the native engine.
//
// The forward is the module's, rewritten where the algebra is exact (same value with dropout
// off, to float rounding; same distribution with dropout on, every dropout mask still drawn per
// node, box and edge where the module applies it):
// - node_mlp's last layer, the joint embedding and the attention's query and key projections
//   are one layer: f = h W + (b + e_i), and q'_i = s Wk^T (Wq f_i + bq), so that
//   q'_i . t_j = s (Q_i . K_j - Q_i . bk): the dropped term is constant over the tokens j, which
//   the softmax ignores. The key projection of the tokens is never computed.
// - phi_e's first layer on [f_i, f_j] is W_a f_i + W_b f_j, each computed once per node.
// - phi_e's last layer (no activation after it) commutes with the sum over the edges:
//   sum_j e_ij (W g_ij + b) = W sum_j e_ij g_ij + deg_i b, and then folds into phi_v's first
//   layer; phi_v's last layer folds into the head's first (Mlp::fold_linear_pairs).
// - Every message-passing layer (phi_e, phi_v, then message_layers.<k>.phi_e/phi_v when the
//   model has more than one) is such a stage; the last one's update runs on into the head.
#include <algorithm>
#include <cmath>

#include "native_layers.h"

namespace simpnet::native {

namespace {

class SimpNetNetwork : public Network {
 public:
  SimpNetNetwork(TensorSet& t, const NativeModelInfo& info)
      : dof_(info.dof), features_(feature_count(info.feature_kind)),
        tokens_encoder_(info.obstacle_encoder == "tokens"), slots_(info.max_obstacles) {
    norm_ = Normalisation::take(t, dof_, features_);
    Mlp node = Mlp::take(t, "node_mlp", features_, -1);
    d_ = node.out();
    const Tensor& je = t.take("joint_embedding", {dof_, d_});
    if (tokens_encoder_) {
      encoder_ = Mlp::take(t, "encoder.net", 6, d_);
    } else {
      if (slots_ < 1) t.fail("a concat encoder needs max_obstacles >= 1");
      encoder_ = Mlp::take(t, "encoder.net", 6 * slots_, dof_ * d_);
    }
    const Dense query = Dense::take(t, "attention.query", d_);
    const Dense key = Dense::take(t, "attention.key", d_);
    value_ = Dense::take(t, "attention.value", d_);
    for (const Dense* l : {&query, &key, static_cast<const Dense*>(&value_)})
      if (l->out != d_) t.fail("attention projections must be " + std::to_string(d_) + " wide");
    norm_weight_ = Eigen::Map<const Eigen::VectorXf>(t.take("attention.norm.weight", {d_}).data.data(), d_);
    norm_bias_ = Eigen::Map<const Eigen::VectorXf>(t.take("attention.norm.bias", {d_}).data.data(), d_);
    std::vector<std::pair<Mlp, Mlp>> layers;
    layers.emplace_back(Mlp::take(t, "phi_e", 2 * d_, d_), Mlp::take(t, "phi_v", 2 * d_, d_));
    for (int k = 0; t.has("message_layers." + std::to_string(k) + ".phi_e.0.weight"); ++k) {
      const std::string prefix = "message_layers." + std::to_string(k) + ".";
      layers.emplace_back(Mlp::take(t, prefix + "phi_e", 2 * d_, d_), Mlp::take(t, prefix + "phi_v", 2 * d_, d_));
    }
    const Mlp head = Mlp::take(t, "head", d_, 2);
    const Tensor& e = t.take("edge_mask", {dof_, 3});
    edge_mask_ = Eigen::Map<const Eigen::VectorXf>(e.data.data(), dof_ * 3);
    const double scale = 1.0 / std::sqrt(static_cast<double>(d_));

    // Node stage: the hidden layers, then [f | q'] from one layer with a per-joint bias.
    node_hidden_.layers.assign(node.layers.begin(), node.layers.end() - 1);
    const Dense& last = node.layers.back();
    const Eigen::MatrixXd m = query.weight_t.cast<double>() * key.weight_t.transpose().cast<double>() * scale;
    const Eigen::MatrixXd last_w = last.weight_t.cast<double>();
    node_out_.in = last.in, node_out_.out = 2 * d_, node_out_.bias_period = dof_;
    node_out_.weight_t.resize(last.in, 2 * d_);
    node_out_.weight_t << last.weight_t, (last_w * m).cast<float>();
    node_out_.bias.resize(dof_, 2 * d_);
    const Eigen::RowVectorXd query_bias =
        query.bias.cast<double>() * key.weight_t.transpose().cast<double>() * scale;
    for (int i = 0; i < dof_; ++i) {
      const Eigen::RowVectorXd f_bias =
          last.bias.cast<double>() + Eigen::Map<const RowMatrixF>(je.data.data() + i * d_, 1, d_).cast<double>();
      node_out_.bias.row(i) << f_bias.cast<float>(), (f_bias * m + query_bias).cast<float>();
    }

    ld_fq_ = 2 * d_;
    max_width_ = 2 * d_;
    for (std::size_t k = 0; k < layers.size(); ++k) {
      stages_.push_back(make_stage(layers[k].first, layers[k].second));
      if (k + 1 == layers.size())
        stages_.back().post.layers.insert(stages_.back().post.layers.end(), head.layers.begin(), head.layers.end());
      Stage& st = stages_.back();
      st.post.fold_linear_pairs();
      ld_fq_ = std::max(ld_fq_, d_ + st.hw);
      max_width_ = std::max({max_width_, 2 * st.h, st.hw, st.post.max_width()});
      if (!st.edge_mid.layers.empty()) max_width_ = std::max(max_width_, st.edge_mid.max_width());
      max_h_ = std::max(max_h_, st.h), max_hw_ = std::max(max_hw_, st.hw);
      any_mid_ = any_mid_ || !st.edge_mid.layers.empty();
    }
    for (const Mlp* l : {&node_hidden_, &encoder_})
      if (!l->layers.empty()) max_width_ = std::max(max_width_, l->max_width());
  }

  // One message-passing layer: phi_e's first layer split per node (pair), its middle layers per
  // edge, and [f | sum_j e_ij g_ij] -> phi_v (its first layer with phi_e's last folded in),
  // then (the last stage) the head.
  struct Stage {
    bool split = false;
    int h = 0, hw = 0;
    Dense pair;
    Mlp edge_mid, post;
  };

  Stage make_stage(const Mlp& phi_e, const Mlp& phi_v) const {
    Stage st;
    st.split = phi_e.layers.size() > 1;
    const Dense& e_last = phi_e.layers.back();
    st.hw = e_last.in;
    if (st.split) {
      const Dense& first = phi_e.layers.front();
      st.h = first.out;
      st.pair.in = d_, st.pair.out = 2 * st.h;
      st.pair.weight_t.resize(d_, 2 * st.h);
      st.pair.weight_t << first.weight_t.topRows(d_), first.weight_t.bottomRows(d_);
      st.pair.bias = RowMatrixF::Zero(1, 2 * st.h);
      st.pair.bias.leftCols(st.h) = first.bias;
      st.pair.alpha = first.alpha;
      st.pair.dropout = first.dropout;
      st.edge_mid.layers.assign(phi_e.layers.begin() + 1, phi_e.layers.end() - 1);
    }
    // phi_v's first layer with phi_e's last folded in (bias b_v + deg_i b_e W_b per joint).
    const Dense& v0 = phi_v.layers.front();
    const Eigen::MatrixXd v0_msg = v0.weight_t.bottomRows(d_).cast<double>();
    Dense update;
    update.in = d_ + st.hw, update.out = v0.out, update.bias_period = dof_, update.alpha = v0.alpha,
    update.dropout = v0.dropout;
    update.weight_t.resize(d_ + st.hw, v0.out);
    update.weight_t << v0.weight_t.topRows(d_), (e_last.weight_t.cast<double>() * v0_msg).cast<float>();
    const Eigen::RowVectorXd message_bias = e_last.bias.cast<double>() * v0_msg;
    update.bias.resize(dof_, v0.out);
    for (int i = 0; i < dof_; ++i) {
      const double degree = edge_mask_[3 * i] + edge_mask_[3 * i + 1] + edge_mask_[3 * i + 2];
      update.bias.row(i) = (v0.bias.cast<double>() + degree * message_bias).cast<float>();
    }
    st.post.layers.push_back(std::move(update));
    st.post.layers.insert(st.post.layers.end(), phi_v.layers.begin() + 1, phi_v.layers.end());
    return st;
  }

  // Messages over the chain (j in i-1, i, i+1, rolled): g_ij per edge, their e-weighted sum
  // per node into f's columns [d, d + hw) (row stride ld) beside f.
  template <class Bufs>
  void messages(const Stage& st, int bn, float* f, int ld, const Bufs& u, const Dropout& dropout) const {
    const int n = dof_, d = d_, h = st.h, hw = st.hw;
    if (st.split) {
      const float* hidden = st.edge_mid.layers.empty() ? u.pairs : u.hidden;
      st.pair.apply(bn, f, ld, u.p, 2 * h);
      for (int r = 0; r < bn; ++r) {
        const int i = r % n, base = r - i;
        const int nb[3] = {base + (i + n - 1) % n, r, base + (i + 1) % n};
        const float* a = u.p + static_cast<std::size_t>(r) * 2 * h;
        for (int k = 0; k < 3; ++k) {
          float* pair = u.pairs + (static_cast<std::size_t>(r) * 3 + k) * h;
          const float* c = u.p + static_cast<std::size_t>(nb[k]) * 2 * h + h;
          for (int v = 0; v < h; ++v) pair[v] = a[v] + c[v];
        }
      }
      Mlp::activate(st.pair, bn * 3, u.pairs, h, dropout, h);
      if (!st.edge_mid.layers.empty())
        st.edge_mid.run(bn * 3, u.pairs, h, u.hidden, hw, u.scratch, dropout, 0, -1, st.pair.dropped(dropout));
      for (int r = 0; r < bn; ++r) {
        const int i = r % n;
        float* sum = f + static_cast<std::size_t>(r) * ld + d;
        std::fill(sum, sum + hw, 0.0f);
        for (int k = 0; k < 3; ++k) {
          const float e = edge_mask_[3 * i + k];
          if (e == 0.0f) continue;
          const float* g = hidden + (static_cast<std::size_t>(r) * 3 + k) * hw;
          for (int v = 0; v < hw; ++v) sum[v] += e * g[v];
        }
      }
    } else {
      // phi_e is one layer: g_ij = [f_i, f_j], so the sum is [deg_i f_i, sum_j e_ij f_j].
      for (int r = 0; r < bn; ++r) {
        const int i = r % n, base = r - i;
        const int nb[3] = {base + (i + n - 1) % n, r, base + (i + 1) % n};
        const float* fi = f + static_cast<std::size_t>(r) * ld;
        float* sum = f + static_cast<std::size_t>(r) * ld + d;
        std::fill(sum, sum + 2 * d, 0.0f);
        for (int k = 0; k < 3; ++k) {
          const float e = edge_mask_[3 * i + k];
          if (e == 0.0f) continue;
          const float* fj = f + static_cast<std::size_t>(nb[k]) * ld;
          for (int v = 0; v < d; ++v) sum[v] += e * fi[v], sum[d + v] += e * fj[v];
        }
      }
    }
  }

  // The obstacle encoder on `rows` samples' boxes (m slots each) -> their tokens.
  void encode(int rows, int m, const float* boxes, float* tok, float* scratch, const Dropout& dropout) const {
    if (tokens_encoder_)
      encoder_.run(rows * m, boxes, 6, tok, d_, scratch, dropout);
    else
      encoder_.run_shared_input(rows, boxes, 6 * m, tok, dof_ * d_, scratch, dropout);
  }

  // Tokens and values without the encoder's dropout: cached per plan (EncoderCache::fill), the
  // cached row's tokens followed by their values.
  template <class Bufs>
  void encode_cached(int b, int m, int t, const Bufs& u, EncoderCache& cache) const {
    const std::size_t in = static_cast<std::size_t>(m) * 6, width = static_cast<std::size_t>(t) * d_;
    cache.fill(
        b, u.boxes, in, 2 * width,
        [&](int r) {
          float* tok = u.tok + r * width;
          encode(1, m, u.boxes + r * in, tok, u.scratch, Dropout{});
          if (t > 0) value_.apply(t, tok, d_, u.val + r * width, d_);
        },
        [&](int r, float* slot) {
          std::copy_n(u.tok + r * width, width, slot);
          std::copy_n(u.val + r * width, width, slot + width);
        },
        [&](int r, const float* cached) {
          std::copy_n(cached, width, u.tok + r * width);
          std::copy_n(cached + width, width, u.val + r * width);
        });
  }

  int tokens(const PassShape& s) const { return tokens_encoder_ ? s.obstacles : dof_; }
  int box_slots(const PassShape& s) const { return tokens_encoder_ ? s.obstacles : slots_; }

  // The forward pass's buffers, taken in one place for both sizing and running.
  struct Buffers {
    float *x, *h, *fq, *next, *boxes, *tok, *val, *scores, *p, *pairs, *hidden, *sincos, *scratch;
  };
  template <class Take>
  Buffers layout(const PassShape& s, Take take) const {
    const std::size_t b = s.batch, n = dof_, d = d_, t = tokens(s), m = box_slots(s), bn = b * n;
    const std::size_t rows = std::max({bn * 3, b * t, b * m, b});
    Buffers u;
    u.x = take(bn * features_);
    u.h = take(node_hidden_.layers.empty() ? 0 : bn * node_hidden_.out());
    u.fq = take(bn * ld_fq_), u.next = take(stages_.size() > 1 ? bn * ld_fq_ : 0), u.boxes = take(b * m * 6), u.tok = take(b * t * d), u.val = take(b * t * d);
    u.scores = take(std::max<std::size_t>(t, 1));
    u.p = take(bn * 2 * max_h_), u.pairs = take(bn * 3 * max_h_);
    u.hidden = any_mid_ ? take(bn * 3 * max_hw_) : nullptr;
    u.sincos = take(bn * 2), u.scratch = take(2 * rows * max_width_);
    return u;
  }

  std::size_t workspace_floats(const PassShape& s) const override {
    std::size_t total = 0;
    layout(s, [&total](std::size_t floats) -> float* {
      total += Arena::rounded(floats);
      return nullptr;
    });
    return total;
  }

  void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, EncoderCache* cache,
               float* out) const override {
    const PassShape s{q.batch, dof_, q.obstacles};
    const int b = q.batch, n = dof_, d = d_, t = tokens(s), m = box_slots(s), bn = b * n, ld = ld_fq_;
    const Buffers u = layout(s, [&arena](std::size_t floats) { return arena.take(floats); });

    // Node embedding f and the projected queries q' (one layer), from the normalised features.
    const int nf = n * features_;
    for (int r = 0; r < b; ++r)
      for (int i = 0; i < nf; ++i)
        u.x[r * nf + i] = (q.node_features[r * nf + i] - norm_.node_mean[i]) / norm_.node_std[i];
    if (node_hidden_.layers.empty()) {
      node_out_.apply(bn, u.x, features_, u.fq, ld);
    } else {
      node_hidden_.run(bn, u.x, features_, u.h, node_hidden_.out(), u.scratch, dropout);
      node_out_.apply(bn, u.h, node_hidden_.out(), u.fq, ld, node_hidden_.layers.back().dropped(dropout));
    }

    // Obstacle tokens (the concat MLP's (B, dof * d) output is already (B, dof, d)), values.
    norm_.boxes(q, m, u.boxes);
    if (cache != nullptr) {
      encode_cached(b, m, t, u, *cache);
    } else {
      encode(b, m, u.boxes, u.tok, u.scratch, dropout);
      if (t > 0) value_.apply(b * t, u.tok, d, u.val, d);
    }

    // Cross-attention, residual, LayerNorm, in place on f.
    for (int r = 0; r < b; ++r) {
      float* fr = u.fq + static_cast<std::size_t>(r) * n * ld;
      const std::uint8_t* mask = tokens_encoder_ ? q.mask + static_cast<std::size_t>(r) * q.obstacles : nullptr;
      const std::size_t tr = static_cast<std::size_t>(r) * t * d;
      native::attend(n, t, d, fr + d, ld, u.tok + tr, u.val + tr, mask, fr, ld, norm_weight_.data(),
                     norm_bias_.data(), u.scores);
    }

    // Message passing, stage by stage on f (fq's first d columns); the last stage ends in the head.
    float* f = u.fq;
    float* next = u.next;
    for (std::size_t k = 0; k < stages_.size(); ++k) {
      const Stage& st = stages_[k];
      messages(st, bn, f, ld, u, dropout);
      if (k + 1 < stages_.size()) {
        st.post.run(bn, f, ld, next, ld, u.scratch, dropout);
        std::swap(f, next);
      } else {
        st.post.run(bn, f, ld, u.sincos, 2, u.scratch, dropout);
      }
    }
    write_angles(bn, u.sincos, out);
  }

 private:
  int dof_, features_, d_ = 0;
  bool tokens_encoder_;
  int slots_;
  int ld_fq_ = 0, max_width_ = 0, max_h_ = 0, max_hw_ = 0;
  bool any_mid_ = false;
  Normalisation norm_;
  Mlp node_hidden_, encoder_;
  std::vector<Stage> stages_;
  Dense node_out_, value_;
  Eigen::VectorXf norm_weight_, norm_bias_, edge_mask_;
};

}  // namespace

std::unique_ptr<Network> make_simpnet(TensorSet& t, const NativeModelInfo& info) {
  return std::make_unique<SimpNetNetwork>(t, info);
}

}  // namespace simpnet::native
