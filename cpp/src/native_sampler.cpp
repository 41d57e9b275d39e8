#include "simpnet/native_sampler.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "native_kernels.h"
#include "simpnet/types.h"

namespace simpnet {

namespace {

using native::DropoutRng;
using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// ---------------------------------------------------------------------------------------------
// File reading (docs/native_format.md). Every size read from the file is bounded before it is
// used to allocate or index.

constexpr char kMagic[8] = {'S', 'I', 'M', 'P', 'N', 'A', 'T', '\0'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kMaxFileBytes = std::size_t{1} << 30;  // 1 GiB
constexpr std::uint32_t kMaxString = 256;
constexpr std::uint32_t kMaxTensors = 4096;
constexpr std::uint32_t kMaxDims = 4;
constexpr std::uint32_t kMaxDim = 1u << 24;
constexpr int kMaxDof = 64;
constexpr int kMaxObstacleSlots = 4096;

std::uint32_t crc32(const unsigned char* data, std::size_t n) {
  static const auto table = [] {
    std::vector<std::uint32_t> t(256);
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

struct Tensor {
  std::vector<int> shape;
  std::vector<float> data;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t end, std::string source)
      : bytes_(bytes), end_(end), source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(source_ + ": " + what);
  }
  void need(std::size_t n, const char* what) const {
    if (end_ - pos_ < n)
      fail(std::string("truncated file (") + what + " needs " + std::to_string(n) + " bytes at offset " +
           std::to_string(pos_) + ", " + std::to_string(end_ - pos_) + " left)");
  }
  void skip(std::size_t n) {
    need(n, "header");
    pos_ += n;
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    const auto* p = reinterpret_cast<const unsigned char*>(bytes_.data() + pos_);
    pos_ += 4;
    return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
  }
  float f32(const char* what) {
    const std::uint32_t bits = u32(what);
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
  }
  std::string str(const char* what) {
    const std::uint32_t n = u32(what);
    if (n > kMaxString) fail(std::string(what) + ": string of " + std::to_string(n) + " bytes (at most 256)");
    need(n, what);
    std::string s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void floats(std::size_t n, float* out, const std::string& what) {
    if (n > (end_ - pos_) / 4) need(n * 4, what.c_str());
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t bits;
      std::memcpy(&bits, bytes_.data() + pos_ + 4 * i, 4);  // little-endian hosts only (checked at load)
      std::memcpy(out + i, &bits, 4);
    }
    pos_ += 4 * n;
  }
  std::size_t pos() const { return pos_; }
  const std::string& source() const { return source_; }

 private:
  const std::string& bytes_;
  std::size_t end_;
  std::size_t pos_ = 0;
  std::string source_;
};

// The tensors of the file by state_dict name; the architecture builders take each one by name
// and shape, and load() rejects any left untaken (a file for another architecture).
class TensorSet {
 public:
  TensorSet(std::map<std::string, Tensor> tensors, std::string source)
      : tensors_(std::move(tensors)), source_(std::move(source)) {}

  bool has(const std::string& name) const { return tensors_.count(name) > 0; }
  const std::vector<int>& shape(const std::string& name) const { return find(name).shape; }

  /// The tensor `name`, checked to have `shape` (-1 = any extent).
  const Tensor& take(const std::string& name, std::vector<int> shape) {
    const Tensor& t = find(name);
    bool ok = t.shape.size() == shape.size();
    for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || shape[i] == t.shape[i];
    if (!ok) fail("tensor '" + name + "' has shape " + shape_string(t.shape) + ", expected " + shape_string(shape));
    taken_.insert(name);
    return t;
  }
  void check_all_taken() const {
    for (const auto& [name, t] : tensors_)
      if (!taken_.count(name)) fail("unexpected tensor '" + name + "' (not part of this architecture)");
  }
  [[noreturn]] void fail(const std::string& what) const { throw std::invalid_argument(source_ + ": " + what); }

  static std::string shape_string(const std::vector<int>& s) {
    std::string out = "(";
    for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + (s[i] < 0 ? std::string("*") : std::to_string(s[i]));
    return out + ")";
  }

 private:
  const Tensor& find(const std::string& name) const {
    const auto it = tensors_.find(name);
    if (it == tensors_.end()) fail("missing tensor '" + name + "'");
    return it->second;
  }
  std::map<std::string, Tensor> tensors_;
  std::set<std::string> taken_;
  std::string source_;
};

// ---------------------------------------------------------------------------------------------
// Layers

struct Dropout {
  DropoutRng* rng = nullptr;  // null: off
  float keep = 1.0f;
};

// nn.Linear with its weight stored transposed (in x out) for native::linear.
struct Dense {
  int in = 0, out = 0;
  RowMatrixF weight_t;
  Eigen::VectorXf bias;
  Eigen::VectorXf alpha;  // PReLU slopes (1 or out) of a hidden layer; empty for the last
  bool dropout = false;   // a hidden layer followed by Dropout

  static Dense take(TensorSet& t, const std::string& prefix, int in = -1) {
    Dense d;
    const Tensor& w = t.take(prefix + ".weight", {-1, in});
    d.out = w.shape[0];
    d.in = w.shape[1];
    const Tensor& b = t.take(prefix + ".bias", {d.out});
    d.weight_t = Eigen::Map<const RowMatrixF>(w.data.data(), d.out, d.in).transpose();
    d.bias = Eigen::Map<const Eigen::VectorXf>(b.data.data(), d.out);
    return d;
  }
  void apply(int rows, const float* x, int ldx, float* y, int ldy) const {
    native::linear(rows, in, out, x, ldx, weight_t.data(), bias.data(), y, ldy);
  }
};

// models.mlp: Linear, then PReLU and Dropout after every hidden layer (Sequential indices 3k,
// 3k+1, 3k+2), a last Linear. A hidden layer without Dropout (MPNet's last, as the original
// PNet) shows as its PReLU followed directly by the next Linear.
struct Mlp {
  std::vector<Dense> layers;

  static Mlp take(TensorSet& t, const std::string& prefix, int in, int out) {
    Mlp m;
    for (int k = 0;;) {
      Dense d = Dense::take(t, prefix + "." + std::to_string(k), m.layers.empty() ? in : m.layers.back().out);
      const std::string prelu = prefix + "." + std::to_string(k + 1) + ".weight";
      const bool hidden = t.has(prelu);
      if (hidden) {
        const Tensor& a = t.take(prelu, {-1});
        if (a.shape[0] != 1 && a.shape[0] != d.out)
          t.fail("tensor '" + prelu + "' has " + std::to_string(a.shape[0]) + " slopes, expected 1 or " +
                 std::to_string(d.out));
        d.alpha = Eigen::Map<const Eigen::VectorXf>(a.data.data(), a.shape[0]);
        d.dropout = !t.has(prefix + "." + std::to_string(k + 2) + ".weight");
      }
      m.layers.push_back(std::move(d));
      if (!hidden) break;
      if (m.layers.size() > 64) t.fail("'" + prefix + "': more than 64 layers");
      k += m.layers.back().dropout ? 3 : 2;
    }
    if (out >= 0 && m.layers.back().out != out)
      t.fail("'" + prefix + "' outputs " + std::to_string(m.layers.back().out) + " values, expected " +
             std::to_string(out));
    return m;
  }
  int in() const { return layers.front().in; }
  int out() const { return layers.back().out; }
  int max_width() const {
    int w = 0;
    for (const Dense& d : layers) w = std::max(w, d.out);
    return w;
  }

  /// Layers [begin, end) on rows x (stride ldx) into y (stride ldy); hidden layers are followed
  /// by PReLU and dropout. `scratch` holds 2 * rows * max_width() floats.
  void run(int rows, const float* x, int ldx, float* y, int ldy, float* scratch, const Dropout& dropout,
           int begin = 0, int end = -1) const {
    if (end < 0) end = static_cast<int>(layers.size());
    const float* src = x;
    int ld_src = ldx;
    for (int k = begin; k < end; ++k) {
      const Dense& d = layers[k];
      const bool last = k + 1 == end;
      float* dst = last ? y : scratch + static_cast<std::size_t>((k - begin) % 2) * rows * max_width();
      const int ld_dst = last ? ldy : d.out;
      d.apply(rows, src, ld_src, dst, ld_dst);
      if (d.alpha.size() > 0) activate(d, rows, dst, ld_dst, dropout);
      src = dst;
      ld_src = ld_dst;
    }
  }
  static void activate(const Dense& d, int rows, float* v, int ld, const Dropout& dropout) {
    native::activate(rows, d.out, v, ld, d.alpha.data(), static_cast<int>(d.alpha.size()),
                     d.dropout ? dropout.rng : nullptr, dropout.keep);
  }
};

// A bump allocator over one float arena: a forward pass reserves its total first (the arena grows
// only then, between calls), then takes slices; taking more than reserved is a bug, not a silent
// reallocation.
class Arena {
 public:
  void reserve(std::size_t floats) {
    if (buffer_.size() < floats) buffer_.assign(floats, 0.0f);
    used_ = 0;
    limit_ = floats;
  }
  float* take(std::size_t floats) {
    floats = (floats + 15) & ~std::size_t{15};  // 64-byte slices
    if (used_ + floats > limit_) throw std::logic_error("native sampler: workspace undersized");
    float* p = buffer_.data() + used_;
    used_ += floats;
    return p;
  }
  static std::size_t rounded(std::size_t floats) { return (floats + 15) & ~std::size_t{15}; }

 private:
  std::vector<float> buffer_;
  std::size_t used_ = 0, limit_ = 0;
};

// The shape a forward pass sees.
struct PassShape {
  int batch, dof, obstacles;
};

// One architecture's forward: writes (B, dof) angles.
class Network {
 public:
  virtual ~Network() = default;
  virtual std::size_t workspace_floats(const PassShape& s) const = 0;
  virtual void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, float* out) const = 0;
};

// The z-score buffers every model holds (models.SamplerBase).
struct Normalisation {
  Eigen::VectorXf node_mean, node_std;  // dof * F
  float box_mean[6], box_std[6];
  float corner_mean[3], corner_std[3];

  static Normalisation take(TensorSet& t, int dof, int features) {
    Normalisation n;
    const Tensor& nm = t.take("node_mean", {dof, features});
    const Tensor& ns = t.take("node_std", {dof, features});
    n.node_mean = Eigen::Map<const Eigen::VectorXf>(nm.data.data(), dof * features);
    n.node_std = Eigen::Map<const Eigen::VectorXf>(ns.data.data(), dof * features);
    std::copy_n(t.take("box_mean", {6}).data.data(), 6, n.box_mean);
    std::copy_n(t.take("box_std", {6}).data.data(), 6, n.box_std);
    std::copy_n(t.take("corner_mean", {3}).data.data(), 3, n.corner_mean);
    std::copy_n(t.take("corner_std", {3}).data.data(), 3, n.corner_std);
    return n;
  }
  // (obstacles - box_mean) / box_std, zeroed where the mask is 0, into `slots` rows per sample
  // (the rows past the query's boxes zero): models.SamplerBase.normalised_boxes + the padding.
  void boxes(const SamplerQuery& q, int slots, float* out) const {
    for (int b = 0; b < q.batch; ++b)
      for (int i = 0; i < slots; ++i) {
        float* row = out + (static_cast<std::size_t>(b) * slots + i) * 6;
        const std::size_t src = static_cast<std::size_t>(b) * q.obstacles + i;
        const bool real = i < q.obstacles && q.mask[src] != 0;
        for (int c = 0; c < 6; ++c)
          row[c] = real ? (q.boxes[src * 6 + c] - box_mean[c]) / box_std[c] : 0.0f;
      }
  }
};

inline void write_angles(int rows, const float* sincos, float* out) {
  for (int i = 0; i < rows; ++i) out[i] = std::atan2(sincos[2 * i], sincos[2 * i + 1]);
}

// ---------------------------------------------------------------------------------------------
// SIMPNet / RelaxedFK-SIMPNet (models.SIMPNet)

class SimpNetNetwork : public Network {
 public:
  SimpNetNetwork(TensorSet& t, const NativeModelInfo& info)
      : dof_(info.dof), features_(feature_count(info.feature_kind)),
        tokens_encoder_(info.obstacle_encoder == "tokens"), slots_(info.max_obstacles) {
    norm_ = Normalisation::take(t, dof_, features_);
    node_mlp_ = Mlp::take(t, "node_mlp", features_, -1);
    d_ = node_mlp_.out();
    const Tensor& je = t.take("joint_embedding", {dof_, d_});
    joint_embedding_ = Eigen::Map<const Eigen::VectorXf>(je.data.data(), dof_ * d_);
    if (tokens_encoder_) {
      encoder_ = Mlp::take(t, "encoder.net", 6, d_);
    } else {
      if (slots_ < 1) t.fail("a concat encoder needs max_obstacles >= 1");
      encoder_ = Mlp::take(t, "encoder.net", 6 * slots_, dof_ * d_);
    }
    query_ = Dense::take(t, "attention.query", d_);
    key_ = Dense::take(t, "attention.key", d_);
    value_ = Dense::take(t, "attention.value", d_);
    for (const Dense* l : {&query_, &key_, &value_})
      if (l->out != d_) t.fail("attention projections must be " + std::to_string(d_) + " wide");
    const Tensor& g = t.take("attention.norm.weight", {d_});
    const Tensor& beta = t.take("attention.norm.bias", {d_});
    norm_weight_ = Eigen::Map<const Eigen::VectorXf>(g.data.data(), d_);
    norm_bias_ = Eigen::Map<const Eigen::VectorXf>(beta.data.data(), d_);
    phi_e_ = Mlp::take(t, "phi_e", 2 * d_, d_);
    phi_v_ = Mlp::take(t, "phi_v", 2 * d_, d_);
    head_ = Mlp::take(t, "head", d_, 2);
    const Tensor& e = t.take("edge_mask", {dof_, 3});
    edge_mask_ = Eigen::Map<const Eigen::VectorXf>(e.data.data(), dof_ * 3);
    edge_count_.resize(dof_);
    for (int i = 0; i < dof_; ++i) edge_count_[i] = edge_mask_[3 * i] + edge_mask_[3 * i + 1] + edge_mask_[3 * i + 2];
    scale_ = static_cast<float>(1.0 / std::sqrt(static_cast<double>(d_)));
    max_width_ = 2 * d_;
    for (const Mlp* m : {&node_mlp_, &encoder_, &phi_e_, &phi_v_, &head_}) max_width_ = std::max(max_width_, m->max_width());
  }

  int tokens(const PassShape& s) const { return tokens_encoder_ ? s.obstacles : dof_; }
  int box_slots(const PassShape& s) const { return tokens_encoder_ ? s.obstacles : slots_; }

  // The forward pass's buffers, taken in one place for both sizing and running.
  struct Buffers {
    float *x, *f, *boxes, *tok, *qry, *key, *val, *scores, *p_i, *p_j, *pairs, *hidden, *summed, *cat, *f2,
        *sincos, *scratch;
  };
  template <class Take>
  Buffers layout(const PassShape& s, Take take) const {
    const std::size_t b = s.batch, n = dof_, d = d_, t = tokens(s), m = box_slots(s), bn = b * n;
    const std::size_t h = pair_width(), hw = hidden_width();
    const std::size_t rows = std::max({bn * 3, b * t, b * m, b});
    Buffers u;
    u.x = take(bn * features_), u.f = take(bn * d), u.boxes = take(b * m * 6), u.tok = take(b * t * d);
    u.qry = take(bn * d), u.key = take(b * t * d), u.val = take(b * t * d);
    u.scores = take(n * std::max<std::size_t>(t, 1));
    u.p_i = take(bn * h), u.p_j = take(bn * h), u.pairs = take(bn * 3 * h);
    u.hidden = phi_e_.layers.size() > 2 ? take(bn * 3 * hw) : u.pairs;
    u.summed = take(bn * hw), u.cat = take(bn * 2 * d), u.f2 = take(bn * d), u.sincos = take(bn * 2);
    u.scratch = take(2 * rows * max_width_);
    return u;
  }
  // Width of phi_e's first layer output (its hidden pairs), and of the input to its last layer.
  int pair_width() const { return phi_e_.layers.size() > 1 ? phi_e_.layers.front().out : 2 * d_; }
  int hidden_width() const {
    return phi_e_.layers.size() > 1 ? phi_e_.layers[phi_e_.layers.size() - 2].out : 2 * d_;
  }

  std::size_t workspace_floats(const PassShape& s) const override {
    std::size_t total = 0;
    layout(s, [&total](std::size_t floats) -> float* {
      total += Arena::rounded(floats);
      return nullptr;
    });
    return total;
  }

  void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, float* out) const override {
    const PassShape s{q.batch, dof_, q.obstacles};
    const int b = q.batch, n = dof_, d = d_, t = tokens(s), m = box_slots(s), rows_bn = b * n;
    const Buffers u = layout(s, [&arena](std::size_t floats) { return arena.take(floats); });
    float *x = u.x, *f = u.f, *boxes = u.boxes, *tok = u.tok, *qry = u.qry, *key = u.key, *val = u.val,
          *scores = u.scores, *p_i = u.p_i, *p_j = u.p_j, *pairs = u.pairs, *summed = u.summed, *cat = u.cat,
          *f2 = u.f2, *sincos = u.sincos, *scratch = u.scratch;
    const bool split = phi_e_.layers.size() > 1;
    const int h = pair_width();

    // Node embedding: node_mlp((features - mean) / std) + joint_embedding.
    const int nf = n * features_;
    for (int r = 0; r < b; ++r)
      for (int i = 0; i < nf; ++i)
        x[r * nf + i] = (q.node_features[r * nf + i] - norm_.node_mean[i]) / norm_.node_std[i];
    node_mlp_.run(rows_bn, x, features_, f, d, scratch, dropout);
    for (int r = 0; r < b; ++r)
      for (int i = 0; i < n * d; ++i) f[r * n * d + i] += joint_embedding_[i];

    // Obstacle tokens: the concat MLP's (B, dof * d) output is already (B, dof, d).
    norm_.boxes(q, m, boxes);
    if (tokens_encoder_)
      encoder_.run(b * m, boxes, 6, tok, d, scratch, dropout);
    else
      encoder_.run(b, boxes, 6 * m, tok, n * d, scratch, dropout);

    // Cross-attention, residual, LayerNorm.
    query_.apply(rows_bn, f, d, qry, d);
    if (t > 0) {
      key_.apply(b * t, tok, d, key, d);
      value_.apply(b * t, tok, d, val, d);
    }
    for (int r = 0; r < b; ++r) {
      const std::uint8_t* mask = q.mask + static_cast<std::size_t>(r) * q.obstacles;
      for (int i = 0; i < n; ++i) {
        float* sc = scores + i * std::max(t, 1);
        const float* qi = qry + (r * n + i) * d;
        float top = -INFINITY;
        for (int j = 0; j < t; ++j) {
          const float* kj = key + (r * t + j) * d;
          float dot = 0.0f;
          for (int c = 0; c < d; ++c) dot += qi[c] * kj[c];
          const bool real = !tokens_encoder_ || mask[j] != 0;
          sc[j] = real ? dot * scale_ : -1e9f;
          top = std::max(top, sc[j]);
        }
        float sum = 0.0f;
        for (int j = 0; j < t; ++j) sum += (sc[j] = std::exp(sc[j] - top));
        float* fi = f + (r * n + i) * d;
        for (int j = 0; j < t; ++j) {
          const bool real = !tokens_encoder_ || mask[j] != 0;
          const float w = real ? sc[j] / sum : 0.0f;
          if (w == 0.0f) continue;
          const float* vj = val + (r * t + j) * d;
          for (int c = 0; c < d; ++c) fi[c] += w * vj[c];
        }
        layer_norm(fi);
      }
    }

    // Message passing over the chain: m_i = sum_j e_ij phi_e([f_i, f_j]), j in (i-1, i, i+1)
    // (rolled). phi_e's first layer is split (W [f_i, f_j] = W_a f_i + W_b f_j, each computed
    // once per node) and its last layer, being linear, is applied once to the e-weighted sum of
    // the hidden pairs (plus sum_j e_ij times its bias).
    const Dense& first = phi_e_.layers.front();
    if (split) {
      native::linear(rows_bn, d, h, f, d, first.weight_t.data(), first.bias.data(), p_i, h);
      native::linear(rows_bn, d, h, f, d, first.weight_t.data() + static_cast<std::size_t>(d) * h,
                     zeros(h), p_j, h);
    }
    for (int r = 0; r < b; ++r)
      for (int i = 0; i < n; ++i) {
        const int nb[3] = {(i + n - 1) % n, i, (i + 1) % n};
        for (int k = 0; k < 3; ++k) {
          float* pair = pairs + ((r * n + i) * 3 + k) * h;
          if (split) {
            const float* a = p_i + (r * n + i) * h;
            const float* c = p_j + (r * n + nb[k]) * h;
            for (int u = 0; u < h; ++u) pair[u] = a[u] + c[u];
          } else {
            std::memcpy(pair, f + (r * n + i) * d, sizeof(float) * d);
            std::memcpy(pair + d, f + (r * n + nb[k]) * d, sizeof(float) * d);
          }
        }
      }
    const int pair_rows = rows_bn * 3;
    const int last = static_cast<int>(phi_e_.layers.size()) - 1;
    const int width = hidden_width();
    const float* hidden = pairs;
    if (split) {
      Mlp::activate(first, pair_rows, pairs, h, dropout);
      if (last > 1) {
        phi_e_.run(pair_rows, pairs, h, u.hidden, width, scratch, dropout, 1, last);
        hidden = u.hidden;
      }
    }
    for (int r = 0; r < rows_bn; ++r) {
      const int i = r % n;
      float* s_out = summed + r * width;
      for (int u = 0; u < width; ++u) s_out[u] = 0.0f;
      for (int k = 0; k < 3; ++k) {
        const float e = edge_mask_[3 * i + k];
        if (e == 0.0f) continue;
        const float* p = hidden + (r * 3 + k) * width;
        for (int u = 0; u < width; ++u) s_out[u] += e * p[u];
      }
    }
    const Dense& out_layer = phi_e_.layers[last];
    for (int r = 0; r < rows_bn; ++r) std::memcpy(cat + r * 2 * d, f + r * d, sizeof(float) * d);
    out_layer.apply(rows_bn, summed, width, cat + d, 2 * d);
    for (int r = 0; r < rows_bn; ++r) {
      const float extra = edge_count_[r % n] - 1.0f;
      if (extra == 0.0f) continue;
      float* mrow = cat + r * 2 * d + d;
      for (int c = 0; c < d; ++c) mrow[c] += extra * out_layer.bias[c];
    }

    // Update, head, angles.
    phi_v_.run(rows_bn, cat, 2 * d, f2, d, scratch, dropout);
    head_.run(rows_bn, f2, d, sincos, 2, scratch, dropout);
    write_angles(rows_bn, sincos, out);
  }

 private:
  void layer_norm(float* v) const {
    float mean = 0.0f;
    for (int c = 0; c < d_; ++c) mean += v[c];
    mean /= static_cast<float>(d_);
    float var = 0.0f;
    for (int c = 0; c < d_; ++c) var += (v[c] - mean) * (v[c] - mean);
    var /= static_cast<float>(d_);
    const float inv = 1.0f / std::sqrt(var + 1e-5f);
    for (int c = 0; c < d_; ++c) v[c] = (v[c] - mean) * inv * norm_weight_[c] + norm_bias_[c];
  }
  const float* zeros(int n) const {
    if (static_cast<int>(zeros_.size()) < n) throw std::logic_error("native sampler: zero bias undersized");
    return zeros_.data();
  }

  int dof_, features_, d_ = 0;
  bool tokens_encoder_;
  int slots_;
  int max_width_ = 0;
  float scale_ = 1.0f;
  Normalisation norm_;
  Mlp node_mlp_, encoder_, phi_e_, phi_v_, head_;
  Dense query_, key_, value_;
  Eigen::VectorXf joint_embedding_, norm_weight_, norm_bias_, edge_mask_, edge_count_;
  std::vector<float> zeros_ = std::vector<float>(4096, 0.0f);
};

// ---------------------------------------------------------------------------------------------
// MPNet (models.MPNet)

class MpNetNetwork : public Network {
 public:
  MpNetNetwork(TensorSet& t, const NativeModelInfo& info) : dof_(info.dof), slots_(info.max_obstacles) {
    if (slots_ < 1) t.fail("MPNet's concat encoder needs max_obstacles >= 1");
    norm_ = Normalisation::take(t, dof_, 0);
    encoder_ = Mlp::take(t, "encoder.net", 6 * slots_, -1);
    if (encoder_.out() % dof_ != 0) t.fail("MPNet's encoder output is not dof tokens");
    net_ = Mlp::take(t, "net", encoder_.out() + 4 * dof_, 2 * dof_);
    max_width_ = std::max(encoder_.max_width(), net_.max_width());
  }
  std::size_t workspace_floats(const PassShape& s) const override {
    const std::size_t b = s.batch;
    return Arena::rounded(b * slots_ * 6) + Arena::rounded(b * net_.in()) + Arena::rounded(b * 2 * dof_) +
           Arena::rounded(2 * b * max_width_);
  }
  void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, float* out) const override {
    const int b = q.batch, n = dof_, width = net_.in(), enc = encoder_.out();
    float* boxes = arena.take(static_cast<std::size_t>(b) * slots_ * 6);
    float* x = arena.take(static_cast<std::size_t>(b) * width);
    float* sincos = arena.take(static_cast<std::size_t>(b) * 2 * n);
    float* scratch = arena.take(2 * static_cast<std::size_t>(b) * max_width_);
    norm_.boxes(q, slots_, boxes);
    encoder_.run(b, boxes, 6 * slots_, x, width, scratch, dropout);
    for (int r = 0; r < b; ++r) {
      float* row = x + static_cast<std::size_t>(r) * width + enc;
      for (int j = 0; j < n; ++j) {
        const float a = q.q[r * n + j], g = q.q_target[r * n + j];
        row[j] = std::sin(a);
        row[n + j] = std::cos(a);
        row[2 * n + j] = std::sin(g);
        row[3 * n + j] = std::cos(g);
      }
    }
    net_.run(b, x, width, sincos, 2 * n, scratch, dropout);
    write_angles(b * n, sincos, out);
  }

 private:
  int dof_, slots_, max_width_ = 0;
  Normalisation norm_;
  Mlp encoder_, net_;
};

// ---------------------------------------------------------------------------------------------
// KG-Planner (models.KGPlanner)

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
    static_adjacency_ = Eigen::Map<const RowMatrixF>(s.data.data(), 2 * dof_, 2 * dof_);
    const Tensor& c = t.take("corner_offsets", {4, 3});
    corner_offsets_ = Eigen::Map<const RowMatrixF>(c.data.data(), 4, 3);
  }
  static int nodes(int dof, int obstacles) { return 2 * dof + 4 * obstacles; }
  std::size_t workspace_floats(const PassShape& s) const override {
    const std::size_t b = s.batch, nn = nodes(dof_, s.obstacles);
    return 2 * Arena::rounded(b * nn * width_) + Arena::rounded(b * nn * nn) + Arena::rounded(b * nn) +
           Arena::rounded(b * width_) + Arena::rounded(b * 2 * dof_);
  }
  void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, float* out) const override {
    const int b = q.batch, n = dof_, obs = q.obstacles, nn = nodes(n, obs), j2 = 2 * n;
    float* h = arena.take(static_cast<std::size_t>(b) * nn * width_);
    float* z = arena.take(static_cast<std::size_t>(b) * nn * width_);
    float* adj = arena.take(static_cast<std::size_t>(b) * nn * nn);
    float* node_mask = arena.take(static_cast<std::size_t>(b) * nn);
    float* pooled = arena.take(static_cast<std::size_t>(b) * width_);
    float* sincos = arena.take(static_cast<std::size_t>(b) * 2 * n);
    // Nodes [sin, cos, 0] of q and q_target, then 4 normalised top-face corners per real box.
    for (int r = 0; r < b; ++r) {
      float* hr = h + static_cast<std::size_t>(r) * nn * 3;
      float* mr = node_mask + static_cast<std::size_t>(r) * nn;
      for (int j = 0; j < n; ++j) {
        const float a = q.q[r * n + j], g = q.q_target[r * n + j];
        float* joint = hr + j * 3;
        float* goal = hr + (n + j) * 3;
        joint[0] = std::sin(a), joint[1] = std::cos(a), joint[2] = 0.0f;
        goal[0] = std::sin(g), goal[1] = std::cos(g), goal[2] = 0.0f;
      }
      for (int i = 0; i < j2; ++i) mr[i] = 1.0f;
      for (int o = 0; o < obs; ++o) {
        const float* box = q.boxes + (static_cast<std::size_t>(r) * obs + o) * 6;
        const float real = q.mask[static_cast<std::size_t>(r) * obs + o] != 0 ? 1.0f : 0.0f;
        for (int k = 0; k < 4; ++k) {
          float* corner = hr + (j2 + 4 * o + k) * 3;
          for (int c = 0; c < 3; ++c)
            corner[c] = (box[c] + box[3 + c] * corner_offsets_(k, c) - norm_.corner_mean[c]) / norm_.corner_std[c] * real;
          mr[j2 + 4 * o + k] = real;
        }
      }
      // D^-1/2 (A + I) D^-1/2 with A + I: the static block, corners joined to every joint both
      // ways, corner self loops (padding corners: no edges, degree 0 -> zero rows).
      float* a = adj + static_cast<std::size_t>(r) * nn * nn;
      std::fill(a, a + static_cast<std::size_t>(nn) * nn, 0.0f);
      for (int i = 0; i < j2; ++i)
        for (int k = 0; k < j2; ++k) a[i * nn + k] = static_adjacency_(i, k);
      for (int c = j2; c < nn; ++c) {
        for (int i = 0; i < n; ++i) a[i * nn + c] = a[c * nn + i] = mr[c];
        a[c * nn + c] = mr[c];
      }
      for (int i = 0; i < nn; ++i) {
        float degree = 0.0f;
        for (int k = 0; k < nn; ++k) degree += a[i * nn + k];
        z[i] = degree > 0.0f ? 1.0f / std::sqrt(std::max(degree, 1e-12f)) : 0.0f;  // z: scratch here
      }
      for (int i = 0; i < nn; ++i)
        for (int k = 0; k < nn; ++k) a[i * nn + k] *= z[i] * z[k];
    }
    // GCN layers: h = dropout(relu(A_hat (h W^T + b))).
    int w_in = 3;
    for (const Dense& layer : layers_) {
      layer.apply(b * nn, h, w_in, z, layer.out);
      for (int r = 0; r < b; ++r) {
        const float* a = adj + static_cast<std::size_t>(r) * nn * nn;
        const float* zr = z + static_cast<std::size_t>(r) * nn * layer.out;
        float* hr = h + static_cast<std::size_t>(r) * nn * layer.out;
        for (int i = 0; i < nn; ++i) {
          float* hi = hr + i * layer.out;
          for (int c = 0; c < layer.out; ++c) hi[c] = 0.0f;
          for (int k = 0; k < nn; ++k) {
            const float w = a[i * nn + k];
            if (w == 0.0f) continue;
            const float* zk = zr + k * layer.out;
            for (int c = 0; c < layer.out; ++c) hi[c] += w * zk[c];
          }
        }
      }
      native::activate(b * nn, layer.out, h, layer.out, nullptr, 0, dropout.rng, dropout.keep);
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
  RowMatrixF static_adjacency_, corner_offsets_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

struct NativeSampler::Impl {
  NativeModelInfo info;
  bool dropout = true;
  std::unique_ptr<Network> network;

  struct Workspace {
    Arena arena;
  };
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<Workspace>> pool;

  std::unique_ptr<Workspace> acquire() {
    std::lock_guard<std::mutex> lock(pool_mutex);
    if (pool.empty()) return std::make_unique<Workspace>();
    std::unique_ptr<Workspace> w = std::move(pool.back());
    pool.pop_back();
    return w;
  }
  void release(std::unique_ptr<Workspace> w) {
    std::lock_guard<std::mutex> lock(pool_mutex);
    pool.push_back(std::move(w));
  }
};

NativeSampler::NativeSampler(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NativeSampler::~NativeSampler() = default;

std::unique_ptr<NativeSampler> NativeSampler::load(const std::string& path, bool dropout) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileNotFoundError("model: no native sampler file at '" + path + "'");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw std::runtime_error("model: cannot read '" + path + "'");
  if (static_cast<std::size_t>(size) > kMaxFileBytes)
    throw std::invalid_argument("model '" + path + "': " + std::to_string(size) +
                                " bytes, more than a native sampler file may hold (1 GiB)");
  in.seekg(0);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (!in.read(bytes.data(), size)) throw std::runtime_error("model: cannot read '" + path + "'");
  return from_bytes(bytes, dropout, "model '" + path + "'");
}

std::unique_ptr<NativeSampler> NativeSampler::from_bytes(const std::string& bytes, bool dropout,
                                                         const std::string& source) {
  {
    const std::uint32_t probe = 1;
    unsigned char first;
    std::memcpy(&first, &probe, 1);
    if (first != 1) throw std::runtime_error("native sampler: big-endian hosts are not supported");
  }
  if (bytes.size() > kMaxFileBytes) throw std::invalid_argument(source + ": larger than 1 GiB");
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    throw std::invalid_argument(source + ": not a native sampler file (wrong magic; expected \"SIMPNAT\")");
  if (bytes.size() < sizeof(kMagic) + 8)
    throw std::invalid_argument(source + ": truncated file (" + std::to_string(bytes.size()) + " bytes)");
  Reader r(bytes, bytes.size() - 4, source);
  r.skip(sizeof(kMagic));
  const std::uint32_t version = r.u32("version");
  if (version != kVersion)
    r.fail("unsupported native format version " + std::to_string(version) + " (this build reads version " +
           std::to_string(kVersion) + ")");
  {
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + bytes.size() - 4);
    const std::uint32_t stored =
        std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24;
    const std::uint32_t actual = crc32(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size() - 4);
    if (stored != actual)
      r.fail("checksum mismatch (CRC-32 of the contents " + std::to_string(actual) + ", file says " +
             std::to_string(stored) + "): the file is truncated or corrupt");
  }

  auto impl = std::make_unique<Impl>();
  impl->dropout = dropout;
  NativeModelInfo& info = impl->info;
  info.planner = r.str("planner");
  info.obstacle_encoder = r.str("obstacle_encoder");
  const std::string kind = r.str("feature_kind");
  try {
    info.feature_kind = parse_feature_kind(kind, "feature_kind");
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  info.robot = r.str("robot");
  const std::uint32_t dof = r.u32("dof");
  const std::uint32_t slots = r.u32("max_obstacles");
  info.dropout = r.f32("dropout");
  if (dof < 1 || dof > kMaxDof) r.fail("dof " + std::to_string(dof) + " out of range [1, 64]");
  if (slots > kMaxObstacleSlots) r.fail("max_obstacles " + std::to_string(slots) + " out of range [0, 4096]");
  if (!(info.dropout >= 0.0f && info.dropout < 1.0f))
    r.fail("dropout " + std::to_string(info.dropout) + " is not a probability in [0, 1)");
  info.dof = static_cast<int>(dof);
  info.max_obstacles = static_cast<int>(slots);

  const std::uint32_t count = r.u32("tensor count");
  if (count > kMaxTensors) r.fail("tensor count " + std::to_string(count) + " (at most 4096)");
  std::map<std::string, Tensor> tensors;
  std::size_t total = 0;
  for (std::uint32_t k = 0; k < count; ++k) {
    std::string name = r.str("tensor name");
    const std::uint32_t ndim = r.u32("tensor rank");
    if (ndim > kMaxDims) r.fail("tensor '" + name + "': rank " + std::to_string(ndim) + " (at most 4)");
    Tensor t;
    std::size_t n = 1;
    for (std::uint32_t i = 0; i < ndim; ++i) {
      const std::uint32_t dim = r.u32("tensor shape");
      if (dim > kMaxDim) r.fail("tensor '" + name + "': extent " + std::to_string(dim) + " (at most 2^24)");
      t.shape.push_back(static_cast<int>(dim));
      n *= dim;
      if (n > (bytes.size() - 4 - r.pos()) / 4)
        r.fail("tensor '" + name + "': " + std::to_string(n) + " floats, more than the file holds");
    }
    t.data.resize(n);
    r.floats(n, t.data.data(), "tensor '" + name + "'");
    for (float v : t.data)
      if (!std::isfinite(v)) r.fail("tensor '" + name + "': non-finite values");
    total += n;
    if (!tensors.emplace(std::move(name), std::move(t)).second) r.fail("a tensor name appears twice");
  }
  if (r.pos() != bytes.size() - 4)
    r.fail(std::to_string(bytes.size() - 4 - r.pos()) + " unread bytes before the checksum");
  info.parameters = static_cast<int>(total);

  TensorSet set(std::move(tensors), source);
  if (info.planner == "simpnet" || info.planner == "simpnet-relaxedfk") {
    const FeatureKind want = info.planner == "simpnet" ? FeatureKind::Full : FeatureKind::Relaxed;
    if (info.feature_kind != want)
      r.fail("planner " + info.planner + " reads '" + to_string(want) + "' node features, file says '" + kind + "'");
    if (info.obstacle_encoder != "concat" && info.obstacle_encoder != "tokens")
      r.fail("obstacle_encoder '" + info.obstacle_encoder + "' (SIMPNet: concat or tokens)");
    if (info.obstacle_encoder == "tokens" && info.max_obstacles != 0)
      r.fail("the tokens encoder takes any box count: max_obstacles must be 0");
    impl->network = std::make_unique<SimpNetNetwork>(set, info);
  } else if (info.planner == "mpnet") {
    if (info.feature_kind != FeatureKind::None || info.obstacle_encoder != "concat")
      r.fail("MPNet reads 'none' node features and the concat encoder");
    impl->network = std::make_unique<MpNetNetwork>(set, info);
  } else if (info.planner == "kg-planner") {
    if (info.feature_kind != FeatureKind::None || info.obstacle_encoder != "corners" || info.max_obstacles != 0)
      r.fail("KG-Planner reads 'none' node features, the corners encoder and any box count");
    impl->network = std::make_unique<KgNetwork>(set, info);
  } else {
    r.fail("unknown planner '" + info.planner + "' (simpnet, simpnet-relaxedfk, mpnet or kg-planner)");
  }
  set.check_all_taken();
  return std::unique_ptr<NativeSampler>(new NativeSampler(std::move(impl)));
}

const NativeModelInfo& NativeSampler::info() const { return impl_->info; }
bool NativeSampler::dropout() const { return impl_->dropout; }
FeatureKind NativeSampler::feature_kind() const { return impl_->info.feature_kind; }
int NativeSampler::max_obstacles() const { return impl_->info.max_obstacles; }

void NativeSampler::propose(const SamplerQuery& q, float* out) {
  const NativeModelInfo& info = impl_->info;
  auto bad = [](const std::string& what) { throw SamplerError(SamplerError::Kind::BadShape, "native sampler: " + what); };
  if (q.batch < 1) bad("batch must be >= 1, got " + std::to_string(q.batch));
  if (q.dof != info.dof) bad("the model has " + std::to_string(info.dof) + " joints, the query " + std::to_string(q.dof));
  if (q.features != feature_count(info.feature_kind))
    bad("the model reads " + std::to_string(feature_count(info.feature_kind)) + " features per node, the query has " +
        std::to_string(q.features));
  if (q.obstacles < 0 || (info.max_obstacles > 0 && q.obstacles > info.max_obstacles))
    bad("the model reads at most " + std::to_string(info.max_obstacles) + " boxes, the query has " +
        std::to_string(q.obstacles));
  if (q.obstacles > kMaxObstacleSlots) bad("more than 4096 boxes");
  if (out == nullptr || q.q == nullptr || q.q_target == nullptr || (q.features > 0 && q.node_features == nullptr) ||
      (q.obstacles > 0 && (q.boxes == nullptr || q.mask == nullptr)))
    bad("null input or output buffer");
  std::unique_ptr<Impl::Workspace> ws = impl_->acquire();
  struct Return {
    Impl& impl;
    std::unique_ptr<Impl::Workspace>& ws;
    ~Return() { impl.release(std::move(ws)); }
  } give_back{*impl_, ws};
  ws->arena.reserve(impl_->network->workspace_floats(PassShape{q.batch, info.dof, q.obstacles}));
  DropoutRng rng(q.seed);
  Dropout dropout;
  if (impl_->dropout && info.dropout > 0.0f) {
    dropout.rng = &rng;
    dropout.keep = 1.0f - info.dropout;
  }
  impl_->network->forward(q, ws->arena, dropout, out);
}

}  // namespace simpnet
