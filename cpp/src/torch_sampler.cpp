#include "simpnet/torch_sampler.h"

#include <torch/script.h>

#include <cctype>
#include <filesystem>
#include <map>
#include <mutex>

#include "simpnet/types.h"

namespace simpnet {

namespace {

// A flat JSON object of strings, numbers, booleans and null: all simpnet.json holds.
class FlatJson {
 public:
  FlatJson(const std::string& text, const std::string& source) : s_(text), source_(source) {
    skip();
    expect('{');
    skip();
    if (peek() == '}') return;
    while (true) {
      skip();
      const std::string key = string_value();
      skip();
      expect(':');
      skip();
      values_[key] = scalar();
      skip();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      expect('}');
      break;
    }
  }
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(source_ + ": malformed simpnet.json (" + what + ")");
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++i_;
  }
  std::string string_value() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\') {
        if (++i_ >= s_.size()) fail("bad escape");
        const char e = s_[i_];
        out += e == 'n' ? '\n' : e == 't' ? '\t' : e;
      } else {
        out += s_[i_];
      }
      ++i_;
    }
    expect('"');
    return out;
  }
  std::string scalar() {
    if (peek() == '"') return "s:" + string_value();
    const std::size_t begin = i_;
    while (i_ < s_.size() && s_[i_] != ',' && s_[i_] != '}' &&
           !std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
    if (i_ == begin) fail("expected a value");
    return "v:" + s_.substr(begin, i_ - begin);
  }

  const std::string& s_;
  const std::string& source_;
  std::size_t i_ = 0;
  std::map<std::string, std::string> values_;
};

// One lock for every libtorch sampler call in the process: seeding the default generator and
// running forward must not interleave with another call.
std::mutex& torch_rng_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

SamplerFileMetadata parse_sampler_metadata(const std::string& json, const std::string& source) {
  const auto values = FlatJson(json, source).values();
  auto get = [&](const std::string& key, bool required, char type) -> std::optional<std::string> {
    const auto it = values.find(key);
    if (it == values.end()) {
      if (required) throw std::invalid_argument(source + ": simpnet.json has no '" + key + "'");
      return std::nullopt;
    }
    if (it->second[0] != type)
      throw std::invalid_argument(source + ": simpnet.json '" + key + "' has the wrong type");
    return it->second.substr(2);
  };
  auto integer = [&](const std::string& key, bool required, int minimum, int maximum) {
    const auto v = get(key, required, 'v');
    if (!v) return 0;
    std::size_t used = 0;
    int value = 0;
    try {
      value = std::stoi(*v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v->size() || value < minimum || value > maximum)
      throw std::invalid_argument(source + ": simpnet.json '" + key + "' must be an integer in [" +
                                  std::to_string(minimum) + ", " + std::to_string(maximum) + "]");
    return value;
  };
  if (const auto format = get("format", false, 's'); format && *format != "simpnet.sampler")
    throw std::invalid_argument(source + ": not a simpnet.sampler file (format '" + *format + "')");
  if (const auto version = get("version", false, 'v'); version && *version != "1")
    throw std::invalid_argument(source + ": unsupported sampler version " + *version);
  SamplerFileMetadata m;
  // The planner name is the Python registry's business (simpnet.planners); the core checks
  // what it computes for the sampler: the feature kind, the sizes.
  m.planner = *get("planner", true, 's');
  m.feature_kind = parse_feature_kind(*get("feature_kind", true, 's'),
                                      (source + ": feature_kind").c_str());
  m.dof = integer("dof", true, 1, kMaxSamplerDof);
  m.max_obstacles = integer("max_obstacles", false, 0, kMaxSamplerObstacles);
  m.robot = get("robot", false, 's').value_or("");
  m.obstacle_encoder = get("obstacle_encoder", false, 's').value_or("");
  return m;
}

struct TorchScriptSampler::Impl {
  torch::jit::script::Module module;
  SamplerFileMetadata metadata;
};

TorchScriptSampler::TorchScriptSampler(const std::string& path, std::optional<bool> dropout)
    : impl_(std::make_unique<Impl>()) {
  if (!std::filesystem::is_regular_file(path))
    throw FileNotFoundError("model: no sampler file at '" + path + "'");
  torch::jit::ExtraFilesMap extra{{"simpnet.json", ""}};
  try {
    impl_->module = torch::jit::load(path, torch::kCPU, extra);
  } catch (const c10::Error& e) {
    throw std::invalid_argument("model: '" + path + "' is not a TorchScript file (" +
                                e.what_without_backtrace() + ")");
  }
  if (extra["simpnet.json"].empty())
    throw std::invalid_argument("model: '" + path + "' has no simpnet.json metadata");
  impl_->metadata = parse_sampler_metadata(extra["simpnet.json"], "model '" + path + "'");
  if (dropout) impl_->module.train(*dropout);
}

TorchScriptSampler::~TorchScriptSampler() = default;

const SamplerFileMetadata& TorchScriptSampler::metadata() const { return impl_->metadata; }
FeatureKind TorchScriptSampler::feature_kind() const { return impl_->metadata.feature_kind; }
int TorchScriptSampler::max_obstacles() const { return impl_->metadata.max_obstacles; }

void TorchScriptSampler::propose(const SamplerQuery& q, float* out) {
  const int64_t b = q.batch, dof = q.dof, f = q.features, n = q.obstacles;
  auto f32 = torch::TensorOptions().dtype(torch::kFloat32);
  // from_blob does not copy; the module must not write to its inputs (the contract's modules
  // do not), so the const_casts are safe.
  std::vector<torch::jit::IValue> inputs{
      torch::from_blob(const_cast<float*>(q.node_features), {b, dof, f}, f32),
      torch::from_blob(const_cast<float*>(q.q), {b, dof}, f32),
      torch::from_blob(const_cast<float*>(q.q_target), {b, dof}, f32),
      torch::from_blob(const_cast<float*>(q.boxes), {b, n, 6}, f32),
      torch::from_blob(const_cast<std::uint8_t*>(q.mask), {b, n},
                       torch::TensorOptions().dtype(torch::kUInt8))
          .to(torch::kBool)};
  torch::jit::IValue result;
  try {
    torch::NoGradGuard no_grad;
    std::lock_guard<std::mutex> lock(torch_rng_mutex());
    // Like torch.default_generator.manual_seed in Python: the generator's own mutex around each
    // access (not around forward, whose kernels take it themselves).
    auto generator = at::detail::getDefaultCPUGenerator();
    at::Tensor state;
    {
      std::lock_guard<std::mutex> generator_lock(generator.mutex());
      state = generator.get_state();
      generator.set_current_seed(q.seed);
    }
    struct Restore {
      at::Generator& g;
      const at::Tensor& s;
      ~Restore() {
        std::lock_guard<std::mutex> generator_lock(g.mutex());
        g.set_state(s);
      }
    } restore{generator, state};
    // encoder_dropout false: the `encoder` submodule in eval mode for this call only (the
    // module's own flags restored after; the process-wide lock above serialises the calls).
    std::optional<torch::jit::Module> encoder;
    if (!q.encoder_dropout) {
      for (const auto& child : impl_->module.named_children())
        if (child.name == "encoder") encoder = child.value;
      if (!encoder)
        throw std::invalid_argument("encoder_dropout: the " + impl_->metadata.planner +
                                    " sampler has no obstacle encoder (no `encoder` submodule); expected true");
    }
    const bool encoder_training = encoder && encoder->is_training();
    struct RestoreEncoder {
      std::optional<torch::jit::Module>& m;
      bool training;
      ~RestoreEncoder() {
        if (m) m->train(training);
      }
    } restore_encoder{encoder, encoder_training};
    if (encoder) encoder->eval();
    result = impl_->module.forward(inputs);
  } catch (const c10::Error& e) {
    throw SamplerError(SamplerError::Kind::Exception,
                       std::string("sampler raised: ") + e.what_without_backtrace());
  }
  if (!result.isTensor())
    throw SamplerError(SamplerError::Kind::BadShape, "sampler output: expected a tensor, got " +
                                                         result.tagKind());
  at::Tensor t = result.toTensor();
  if (t.dim() != 2 || t.size(0) != b || t.size(1) != dof)
    throw SamplerError(SamplerError::Kind::BadShape,
                       "sampler output: expected shape (" + std::to_string(b) + ", " +
                           std::to_string(dof) + "), got " + c10::str(t.sizes()));
  if (!t.is_floating_point())
    throw SamplerError(SamplerError::Kind::BadShape, "sampler output: expected a float tensor");
  t = t.to(torch::kCPU, torch::kFloat32).contiguous();
  std::copy_n(t.data_ptr<float>(), b * dof, out);
}

}  // namespace simpnet
