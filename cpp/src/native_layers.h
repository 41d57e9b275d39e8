#pragma once
// The native sampler engine's building blocks, shared by the architectures (native_simpnet.cpp,
// native_mpnet.cpp, native_kg.cpp) and the file reader (native_sampler.cpp). Private to the core.
#include <Eigen/Core>

#include <cstddef>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "native_kernels.h"
#include "simpnet/native_sampler.h"
#include "simpnet/sampler.h"

namespace simpnet::native {

using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct Tensor {
  std::vector<int> shape;
  std::vector<float> data;
};

// The tensors of a file by state_dict name; the architecture builders take each one by name
// and shape, and the loader rejects any left untaken (a file for another architecture).
class TensorSet {
 public:
  TensorSet(std::map<std::string, Tensor> tensors, std::string source)
      : tensors_(std::move(tensors)), source_(std::move(source)) {}

  bool has(const std::string& name) const { return tensors_.count(name) > 0; }
  /// The tensor `name`, checked to have `shape` (-1 = any extent).
  const Tensor& take(const std::string& name, std::vector<int> shape);
  void check_all_taken() const;
  [[noreturn]] void fail(const std::string& what) const;

 private:
  const Tensor& find(const std::string& name) const;
  std::map<std::string, Tensor> tensors_;
  std::set<std::string> taken_;
  std::string source_;
};

struct Dropout {
  DropoutRng* rng = nullptr;  // null: off
  float keep = 1.0f;
  bool on() const { return rng != nullptr; }
};

// nn.Linear with its weight stored transposed (in x out) for native::linear, and bias_period
// rows of biases (a per-joint bias where layers were folded with per-joint terms).
struct Dense {
  int in = 0, out = 0, bias_period = 1;
  RowMatrixF weight_t;    // in x out
  RowMatrixF bias;        // bias_period x out
  Eigen::VectorXf alpha;  // PReLU slopes (1 or out) of a hidden layer; empty: no activation
  bool dropout = false;   // a hidden layer followed by Dropout

  static Dense take(TensorSet& t, const std::string& prefix, int in = -1);
  /// `second` after `first` (first without activation) as one layer: x W1 W2 + (b1 W2 + b2),
  /// computed in double; the result keeps second's activation and dropout.
  static Dense compose(const Dense& first, const Dense& second);
  bool activated() const { return alpha.size() > 0; }
  /// Whether this layer's output holds dropout's zeros (when dropout is on).
  bool dropped(const Dropout& d) const { return activated() && dropout && d.on(); }
  /// Rows x in (stride ldx) -> rows x out (stride ldy); `sparse_x`: see native::linear.
  void apply(int rows, const float* x, int ldx, float* y, int ldy, bool sparse_x = false) const {
    native::linear(rows, in, out, x, ldx, weight_t.data(), bias.data(), y, ldy, bias_period, sparse_x);
  }
};

// A chain of Dense layers, each activated one followed by PReLU and (where the module has it)
// dropout (models.mlp: Linear, then PReLU and Dropout after every hidden layer, a last Linear;
// a hidden layer without Dropout, MPNet's last as the original PNet, shows as its PReLU followed
// directly by the next Linear).
struct Mlp {
  std::vector<Dense> layers;

  /// models.mlp under `prefix` (Sequential indices 3k, 3k+1, 3k+2); `out` < 0: any width.
  static Mlp take(TensorSet& t, const std::string& prefix, int in, int out);
  int in() const { return layers.front().in; }
  int out() const { return layers.back().out; }
  int max_width() const;
  /// Merges every layer without activation into the next one where that costs no more
  /// multiply-adds (Dense::compose).
  void fold_linear_pairs();

  /// Layers [begin, end) on rows x (stride ldx) into y (stride ldy); activated layers are
  /// followed by PReLU and their dropout. `scratch` holds 2 * rows * max_width() floats. `sparse_x`:
  /// x itself is the output of a dropout (the first layer may skip its zeros).
  void run(int rows, const float* x, int ldx, float* y, int ldy, float* scratch, const Dropout& dropout,
           int begin = 0, int end = -1, bool sparse_x = false) const;
  /// run() where x's rows are often equal (the planner asks B proposals for the same boxes):
  /// then the first layer is computed once and copied to every row before its activation and
  /// dropout (drawn per row as ever): the same sums as run().
  void run_shared_input(int rows, const float* x, int ldx, float* y, int ldy, float* scratch,
                        const Dropout& dropout) const;
  static void activate(const Dense& d, int rows, float* v, int ld, const Dropout& dropout, int cols = -1) {
    native::activate(rows, cols < 0 ? d.out : cols, v, ld, d.alpha.data(), static_cast<int>(d.alpha.size()),
                     d.dropout ? dropout.rng : nullptr, dropout.keep);
  }
};

// A bump allocator over one float (and one int) arena: a forward pass reserves its total first (the arena grows
// only then, between calls), then takes slices; taking more than reserved is a bug, not a silent
// reallocation.
class Arena {
 public:
  void reserve(std::size_t floats, std::size_t ints = 0) {
    if (buffer_.size() < floats) buffer_.assign(floats, 0.0f);
    if (ints_.size() < ints) ints_.assign(ints, 0);
    used_ = used_ints_ = 0;
    limit_ = floats, limit_ints_ = ints;
  }
  float* take(std::size_t floats);
  int* take_ints(std::size_t ints);
  static std::size_t rounded(std::size_t floats) { return (floats + 15) & ~std::size_t{15}; }

 private:
  std::vector<float> buffer_;
  std::vector<int> ints_;
  std::size_t used_ = 0, limit_ = 0, used_ints_ = 0, limit_ints_ = 0;
};

// The obstacle encoder's output for one row of boxes, kept by a workspace between calls when the
// encoder runs without dropout (SamplerQuery::encoder_dropout false): every call of a plan passes
// the same boxes, so the encoder runs once per plan. Its buffers grow on a larger size only (no
// allocation per call once sized).
class EncoderCache {
 public:
  /// The `width` floats stored for input `key` (n floats), or null when the cache holds another
  /// input (or none).
  const float* find(const float* key, std::size_t n, std::size_t width) const;
  /// Makes room for `width` floats computed from `key` (n floats) and returns it; the caller
  /// writes them before the next find().
  float* store(const float* key, std::size_t n, std::size_t width);
  /// The encoder's output (`width` floats a row) for `b` rows of boxes `keys` (n floats a row),
  /// without dropout: a row with the cached boxes gets the cached output (`load(r, cached)`); on a
  /// miss row 0 is encoded (`encode(0)`) and stored (`save(0, slot)`) first; a row with other boxes
  /// (not what a planner asks) is encoded on its own (`encode(r)`).
  template <class Encode, class Save, class Load>
  void fill(int b, const float* keys, std::size_t n, std::size_t width, Encode&& encode, Save&& save,
            Load&& load) {
    const float* hit = find(keys, n, width);
    int r = 0;
    if (hit == nullptr) {
      encode(0);
      float* slot = store(keys, n, width);
      save(0, slot);
      hit = slot;
      r = 1;
    }
    for (; r < b; ++r) {
      if (std::memcmp(keys + r * n, keys, n * sizeof(float)) == 0)  // bitwise, as find()
        load(r, hit);
      else
        encode(r);
    }
  }

 private:
  std::vector<float> key_, value_;
  std::size_t n_ = 0, width_ = 0;
  bool valid_ = false;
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
  virtual std::size_t workspace_ints(const PassShape&) const { return 0; }
  /// `cache` null: the obstacle encoder runs with `dropout` (SPEC). Else without it, its output
  /// taken from (or put in) the cache; the rest of the network still runs with `dropout`.
  virtual void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, EncoderCache* cache,
                       float* out) const = 0;
  /// Whether the network has an obstacle encoder (SamplerQuery::encoder_dropout applies).
  virtual bool has_encoder() const { return true; }
};

std::unique_ptr<Network> make_simpnet(TensorSet& t, const NativeModelInfo& info);
std::unique_ptr<Network> make_mpnet(TensorSet& t, const NativeModelInfo& info);
std::unique_ptr<Network> make_kg_planner(TensorSet& t, const NativeModelInfo& info);

// The z-score buffers every model holds (models.SamplerBase).
struct Normalisation {
  Eigen::VectorXf node_mean, node_std;  // dof * F
  float box_mean[6], box_std[6];
  float corner_mean[3], corner_std[3];

  static Normalisation take(TensorSet& t, int dof, int features);
  // (obstacles - box_mean) / box_std, zeroed where the mask is 0, into `slots` rows per sample
  // (the rows past the query's boxes zero): models.SamplerBase.normalised_boxes + the padding.
  void boxes(const SamplerQuery& q, int slots, float* out) const;
};

/// out[i] = atan2(sincos[2i], sincos[2i + 1]) for i < rows.
void write_angles(int rows, const float* sincos, float* out);

}  // namespace simpnet::native
