// MPNet (models.MPNet) in the native engine: the concat obstacle MLP, then the deep PReLU +
// dropout MLP on [encoding, sin q, cos q, sin q_target, cos q_target]; each layer one GEMM over
// the batch (a sparse pass over the kept inputs where dropout zeroed them: native::linear).
#include <algorithm>
#include <cmath>

#include "native_layers.h"

namespace simpnet::native {

namespace {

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
  void forward(const SamplerQuery& q, Arena& arena, const Dropout& dropout, EncoderCache* cache,
               float* out) const override {
    const int b = q.batch, n = dof_, width = net_.in(), enc = encoder_.out();
    float* boxes = arena.take(static_cast<std::size_t>(b) * slots_ * 6);
    float* x = arena.take(static_cast<std::size_t>(b) * width);
    float* sincos = arena.take(static_cast<std::size_t>(b) * 2 * n);
    float* scratch = arena.take(2 * static_cast<std::size_t>(b) * max_width_);
    norm_.boxes(q, slots_, boxes);
    if (cache == nullptr) {
      encoder_.run_shared_input(b, boxes, 6 * slots_, x, width, scratch, dropout);
    } else {
      // Without the encoder's dropout: the encoding cached per plan (EncoderCache::fill).
      const std::size_t in = static_cast<std::size_t>(slots_) * 6;
      auto row = [&](int r) { return x + static_cast<std::size_t>(r) * width; };
      cache->fill(
          b, boxes, in, enc,
          [&](int r) { encoder_.run(1, boxes + r * in, 6 * slots_, row(r), width, scratch, Dropout{}); },
          [&](int r, float* slot) { std::copy_n(row(r), enc, slot); },
          [&](int r, const float* cached) { std::copy_n(cached, enc, row(r)); });
    }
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

}  // namespace

std::unique_ptr<Network> make_mpnet(TensorSet& t, const NativeModelInfo& info) {
  return std::make_unique<MpNetNetwork>(t, info);
}

}  // namespace simpnet::native
