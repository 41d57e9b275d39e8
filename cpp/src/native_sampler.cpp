#include "simpnet/native_sampler.h"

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

#include "native_layers.h"
#include "simpnet/types.h"

namespace simpnet {

namespace {

using native::Arena;
using native::Dropout;
using native::EncoderCache;
using native::DropoutRng;
using native::PassShape;
using native::Tensor;
using native::TensorSet;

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

}  // namespace

// ---------------------------------------------------------------------------------------------

struct NativeSampler::Impl {
  NativeModelInfo info;
  bool dropout = true;
  std::unique_ptr<native::Network> network;

  struct Workspace {
    Arena arena;
    EncoderCache encoder;  // the encoder's output of the last boxes seen without encoder dropout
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
    impl->network = native::make_simpnet(set, info);
  } else if (info.planner == "mpnet") {
    if (info.feature_kind != FeatureKind::None || info.obstacle_encoder != "concat")
      r.fail("MPNet reads 'none' node features and the concat encoder");
    impl->network = native::make_mpnet(set, info);
  } else if (info.planner == "kg-planner") {
    if (info.feature_kind != FeatureKind::None || info.obstacle_encoder != "corners" || info.max_obstacles != 0)
      r.fail("KG-Planner reads 'none' node features, the corners encoder and any box count");
    impl->network = native::make_kg_planner(set, info);
  } else {
    r.fail("unknown planner '" + info.planner + "' (simpnet, simpnet-relaxedfk, mpnet or kg-planner)");
  }
  set.check_all_taken();
  return std::unique_ptr<NativeSampler>(new NativeSampler(std::move(impl)));
}

const NativeModelInfo& NativeSampler::info() const { return impl_->info; }
bool NativeSampler::dropout() const { return impl_->dropout; }
bool NativeSampler::has_obstacle_encoder() const { return impl_->network->has_encoder(); }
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
  if (!q.encoder_dropout && !has_obstacle_encoder())
    throw std::invalid_argument("encoder_dropout: a " + info.planner +
                                " sampler has no obstacle encoder (its boxes are graph nodes); expected true");
  if (out == nullptr || q.q == nullptr || q.q_target == nullptr || (q.features > 0 && q.node_features == nullptr) ||
      (q.obstacles > 0 && (q.boxes == nullptr || q.mask == nullptr)))
    bad("null input or output buffer");
  std::unique_ptr<Impl::Workspace> ws = impl_->acquire();
  struct Return {
    Impl& impl;
    std::unique_ptr<Impl::Workspace>& ws;
    ~Return() { impl.release(std::move(ws)); }
  } give_back{*impl_, ws};
  const PassShape shape{q.batch, info.dof, q.obstacles};
  ws->arena.reserve(impl_->network->workspace_floats(shape), impl_->network->workspace_ints(shape));
  DropoutRng rng(q.seed);
  Dropout dropout;
  if (impl_->dropout && info.dropout > 0.0f) {
    dropout.rng = &rng;
    dropout.keep = 1.0f - info.dropout;
  }
  impl_->network->forward(q, ws->arena, dropout, q.encoder_dropout ? nullptr : &ws->encoder, out);
}

}  // namespace simpnet
