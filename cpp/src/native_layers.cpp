#include "native_layers.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace simpnet::native {

namespace {
std::string shape_string(const std::vector<int>& s) {
  std::string out = "(";
  for (std::size_t i = 0; i < s.size(); ++i)
    out += (i ? ", " : "") + (s[i] < 0 ? std::string("*") : std::to_string(s[i]));
  return out + ")";
}
}  // namespace

const Tensor& TensorSet::take(const std::string& name, std::vector<int> shape) {
  const Tensor& t = find(name);
  bool ok = t.shape.size() == shape.size();
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || shape[i] == t.shape[i];
  if (!ok) fail("tensor '" + name + "' has shape " + shape_string(t.shape) + ", expected " + shape_string(shape));
  taken_.insert(name);
  return t;
}

void TensorSet::check_all_taken() const {
  for (const auto& [name, t] : tensors_)
    if (!taken_.count(name)) fail("unexpected tensor '" + name + "' (not part of this architecture)");
}

void TensorSet::fail(const std::string& what) const { throw std::invalid_argument(source_ + ": " + what); }

const Tensor& TensorSet::find(const std::string& name) const {
  const auto it = tensors_.find(name);
  if (it == tensors_.end()) fail("missing tensor '" + name + "'");
  return it->second;
}

Dense Dense::take(TensorSet& t, const std::string& prefix, int in) {
  Dense d;
  const Tensor& w = t.take(prefix + ".weight", {-1, in});
  d.out = w.shape[0];
  d.in = w.shape[1];
  const Tensor& b = t.take(prefix + ".bias", {d.out});
  d.weight_t = Eigen::Map<const RowMatrixF>(w.data.data(), d.out, d.in).transpose();
  d.bias = Eigen::Map<const RowMatrixF>(b.data.data(), 1, d.out);
  return d;
}

Dense Dense::compose(const Dense& first, const Dense& second) {
  if (first.activated() || first.out != second.in || (first.bias_period > 1 && second.bias_period > 1))
    throw std::logic_error("native sampler: Dense::compose of incompatible layers");
  const Eigen::MatrixXd w2 = second.weight_t.cast<double>();
  Dense d;
  d.in = first.in;
  d.out = second.out;
  d.weight_t = (first.weight_t.cast<double>() * w2).cast<float>();
  const Eigen::MatrixXd bias = first.bias.cast<double>() * w2;
  d.bias_period = std::max(first.bias_period, second.bias_period);
  d.bias.resize(d.bias_period, d.out);
  for (int p = 0; p < d.bias_period; ++p)
    d.bias.row(p) = (bias.row(first.bias_period > 1 ? p : 0) +
                     second.bias.row(second.bias_period > 1 ? p : 0).cast<double>())
                        .cast<float>();
  d.alpha = second.alpha;
  d.dropout = second.dropout;
  return d;
}

Mlp Mlp::take(TensorSet& t, const std::string& prefix, int in, int out) {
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

int Mlp::max_width() const {
  int w = 0;
  for (const Dense& d : layers) w = std::max(w, d.out);
  return w;
}

void Mlp::fold_linear_pairs() {
  for (std::size_t k = 0; k + 1 < layers.size();) {
    const Dense &a = layers[k], &b = layers[k + 1];
    const long unfolded = static_cast<long>(a.in) * a.out + static_cast<long>(b.in) * b.out;
    if (!a.activated() && static_cast<long>(a.in) * b.out <= unfolded && !(a.bias_period > 1 && b.bias_period > 1)) {
      layers[k] = Dense::compose(a, b);
      layers.erase(layers.begin() + static_cast<long>(k) + 1);
    } else {
      ++k;
    }
  }
}

void Mlp::run(int rows, const float* x, int ldx, float* y, int ldy, float* scratch, const Dropout& dropout,
              int begin, int end, bool sparse_x) const {
  if (end < 0) end = static_cast<int>(layers.size());
  const float* src = x;
  int ld_src = ldx;
  bool sparse = sparse_x;
  for (int k = begin; k < end; ++k) {
    const Dense& d = layers[k];
    const bool last = k + 1 == end;
    float* dst = last ? y : scratch + static_cast<std::size_t>((k - begin) % 2) * rows * max_width();
    const int ld_dst = last ? ldy : d.out;
    d.apply(rows, src, ld_src, dst, ld_dst, sparse);
    if (d.activated()) activate(d, rows, dst, ld_dst, dropout);
    sparse = d.dropped(dropout);
    src = dst;
    ld_src = ld_dst;
  }
}

void Mlp::run_shared_input(int rows, const float* x, int ldx, float* y, int ldy, float* scratch,
                           const Dropout& dropout) const {
  const Dense& first = layers.front();
  bool alike = rows > 1 && layers.size() > 1 && first.bias_period == 1;
  for (int r = 1; alike && r < rows; ++r)
    alike = std::memcmp(x, x + static_cast<std::size_t>(r) * ldx, sizeof(float) * first.in) == 0;
  if (!alike) return run(rows, x, ldx, y, ldy, scratch, dropout);
  // The first layer's output in scratch's second half (run() with begin 1 writes the first).
  float* h = scratch + static_cast<std::size_t>(rows) * max_width();
  first.apply(1, x, ldx, h, first.out);
  for (int r = 1; r < rows; ++r) std::memcpy(h + static_cast<std::size_t>(r) * first.out, h, sizeof(float) * first.out);
  if (first.activated()) activate(first, rows, h, first.out, dropout);
  run(rows, h, first.out, y, ldy, scratch, dropout, 1, -1, first.dropped(dropout));
}

float* Arena::take(std::size_t floats) {
  floats = rounded(floats);  // 64-byte slices
  if (used_ + floats > limit_) throw std::logic_error("native sampler: workspace undersized");
  float* p = buffer_.data() + used_;
  used_ += floats;
  return p;
}

const float* EncoderCache::find(const float* key, std::size_t n, std::size_t width) const {
  if (!valid_ || n != n_ || width != width_ || std::memcmp(key_.data(), key, n * sizeof(float)) != 0)
    return nullptr;
  return value_.data();
}

float* EncoderCache::store(const float* key, std::size_t n, std::size_t width) {
  if (key_.size() < n) key_.resize(n);
  if (value_.size() < width) value_.resize(width);
  std::copy_n(key, n, key_.data());
  n_ = n, width_ = width, valid_ = true;
  return value_.data();
}

int* Arena::take_ints(std::size_t ints) {
  ints = rounded(ints);
  if (used_ints_ + ints > limit_ints_) throw std::logic_error("native sampler: workspace undersized");
  int* p = ints_.data() + used_ints_;
  used_ints_ += ints;
  return p;
}

Normalisation Normalisation::take(TensorSet& t, int dof, int features) {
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

void Normalisation::boxes(const SamplerQuery& q, int slots, float* out) const {
  for (int b = 0; b < q.batch; ++b)
    for (int i = 0; i < slots; ++i) {
      float* row = out + (static_cast<std::size_t>(b) * slots + i) * 6;
      const std::size_t src = static_cast<std::size_t>(b) * q.obstacles + i;
      const bool real = i < q.obstacles && q.mask[src] != 0;
      for (int c = 0; c < 6; ++c) row[c] = real ? (q.boxes[src * 6 + c] - box_mean[c]) / box_std[c] : 0.0f;
    }
}

void write_angles(int rows, const float* sincos, float* out) {
  for (int i = 0; i < rows; ++i) out[i] = std::atan2(sincos[2 * i], sincos[2 * i + 1]);
}

}  // namespace simpnet::native
