#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "arrays.h"
#include "options.h"
#include "simpnet/native_sampler.h"
#include "simpnet/neural_planner.h"
#include "simpnet/node_features.h"
#include "simpnet/path_ops.h"
#include "simpnet/sampler.h"

namespace simpnet::bindings {

namespace {

template <typename T>
py::array_t<T> copy_array(const T* data, std::vector<py::ssize_t> shape) {
  py::array_t<T> out(shape);
  std::copy_n(data, out.size(), out.mutable_data());
  return out;
}

// The Python backend: any callable
//   fn(node_features, q, q_target, obstacles, obstacle_mask, seed) -> (B, dof) array
// (called with the keyword encoder_dropout=False too when the options ask for it; float32 numpy arrays in, the shapes of docs/sampler_contract.md). The planner runs without
// the GIL; propose() takes it only around the call and the conversions.
class PythonSampler : public Sampler {
 public:
  PythonSampler(py::object fn, FeatureKind kind, int max_obstacles)
      : fn_(std::move(fn)), kind_(kind), max_obstacles_(max_obstacles) {}

  FeatureKind feature_kind() const override { return kind_; }
  int max_obstacles() const override { return max_obstacles_; }

  void propose(const SamplerQuery& q, float* out) override {
    py::gil_scoped_acquire gil;
    try {
      const py::ssize_t b = q.batch, dof = q.dof, f = q.features, n = q.obstacles;
      py::array_t<bool> mask({b, n});
      for (py::ssize_t i = 0; i < b * n; ++i) mask.mutable_data()[i] = q.mask[i] != 0;
      py::tuple args = py::make_tuple(copy_array(q.node_features, {b, dof, f}), copy_array(q.q, {b, dof}),
                                      copy_array(q.q_target, {b, dof}), copy_array(q.boxes, {b, n, 6}),
                                      mask, py::int_(q.seed));
      // encoder_dropout=False goes as a keyword (a callable that takes none keeps the six arguments).
      py::object result = q.encoder_dropout ? fn_(*args) : fn_(*args, py::arg("encoder_dropout") = false);
      py::array raw;
      try {
        raw = py::module_::import("numpy").attr("asarray")(result, "float32");
      } catch (py::error_already_set& e) {
        throw SamplerError(SamplerError::Kind::BadShape,
                           std::string("sampler output: expected a (B, dof) array of numbers (") +
                               e.what() + ")");
      }
      auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(raw);
      if (!values || values.ndim() != 2 || values.shape(0) != b || values.shape(1) != dof)
        throw SamplerError(SamplerError::Kind::BadShape,
                           "sampler output: expected shape (" + std::to_string(b) + ", " +
                               std::to_string(dof) + "), got " + shape_of(raw));
      std::copy_n(values.data(), b * dof, out);
    } catch (py::error_already_set& e) {
      // KeyboardInterrupt, SystemExit, ...: not a sampler failure. Kept, raised again by
      // rethrow_interrupt() once plan_neural has unwound (the GIL is held here).
      if (!e.matches(PyExc_Exception)) {
        const std::string what = e.what();
        if (!interrupt_) interrupt_ = std::make_unique<py::error_already_set>(std::move(e));
        throw PlanInterrupted("sampler interrupted: " + what);
      }
      // A Python exception raised by the sampler (released here, GIL held). An exception with an
      // `sampler_error` attribute, a SamplerErrorKind (simpnet.neural.SamplerOutputError), names its kind.
      SamplerError::Kind kind = SamplerError::Kind::Exception;
      const py::object value = e.value();
      if (value && py::hasattr(value, "sampler_error")) {
        try {
          kind = value.attr("sampler_error").cast<SamplerError::Kind>();
        } catch (const py::cast_error&) {
        }
      }
      throw SamplerError(kind, kind == SamplerError::Kind::Exception
                                   ? std::string("sampler raised ") + e.what()
                                   : std::string(py::str(value)));
    }
  }

  /// Raises the BaseException that interrupted the plan again in the caller (GIL held).
  [[noreturn]] void rethrow_interrupt() {
    if (interrupt_) throw py::error_already_set(std::move(*interrupt_));
    raise_interrupt();  // an InterruptScope fired between sampler calls
  }

 private:
  py::object fn_;
  FeatureKind kind_;
  int max_obstacles_;
  std::unique_ptr<py::error_already_set> interrupt_;  // only from the first interrupted call
};

py::array_t<float> features_array(const Robot& robot, FeatureKind kind, const RowMatrix& q,
                                  const RowMatrix& q_goal) {
  const py::ssize_t n = q.rows(), dof = robot.dof(), f = feature_count(kind);
  py::array_t<float> out({n, dof, f});
  float* data = out.mutable_data();
  {
    py::gil_scoped_release release;
    std::vector<double> scratch(node_features_scratch_size(robot.dof()));
    for (py::ssize_t i = 0; i < n; ++i)
      node_features(robot, kind, q.row(i).data(), q_goal.row(q_goal.rows() == 1 ? 0 : i).data(),
                    data + i * dof * f, scratch.data());
  }
  return out;
}

}  // namespace

void bind_neural(py::module_& m) {
  py::enum_<SamplerError::Kind>(m, "SamplerErrorKind", py::arithmetic(), R"doc(
Why a sampler call gave no usable proposal: stats["sampler_error"] of a failed neural plan holds
its value (0 = no error).)doc")
      .value("Exception", SamplerError::Kind::Exception, "the sampler raised")
      .value("NonFinite", SamplerError::Kind::NonFinite, "non-finite output (NaN or inf)")
      .value("BadShape", SamplerError::Kind::BadShape, "output of the wrong shape or type");

  m.attr("MAX_SAMPLER_OBSTACLES") = kMaxSamplerObstacles;
  m.attr("MAX_SAMPLER_DOF") = kMaxSamplerDof;

  OptionsClass<NeuralPlannerOptions>(m, "NeuralPlannerOptions", R"doc(
Settings of a neural plan call (SPEC.md section 5), as fields; defaults and ranges live in the C++
struct. NeuralPlannerOptions(max_steps=100, fallback=True).)doc")
      .field("max_steps", &NeuralPlannerOptions::max_steps, "Sampler steps per bidirectional search (>= 1).")
      .field("resolution", &NeuralPlannerOptions::resolution,
             "Collision resolution, rad (joint-space L2, >= 1e-4): full-path check and success.")
      .field("replan_attempts", &NeuralPlannerOptions::replan_attempts, "Replanning rounds (>= 0).")
      .field("replan_resolutions", &NeuralPlannerOptions::replan_resolutions,
             "Steering resolution of each replanning round (the last repeats).")
      .field("try_direct", &NeuralPlannerOptions::try_direct, "Try the straight segment first.")
      .field("checked_steps", &NeuralPlannerOptions::checked_steps,
             "Drop a proposal whose segment from its chain's head collides (the other chain grows "
             "next); False: the paper's lazy search.")
      .field("fallback", &NeuralPlannerOptions::fallback,
             "Hybrid: OMPL RRTConnect joins what the network cannot.")
      .field("fallback_time", &NeuralPlannerOptions::fallback_time, "Seconds per fallback call (> 0).")
      .field("fallback_after", &NeuralPlannerOptions::fallback_after,
             "With fallback and anytime: seconds into the call before the fallback joins anything "
             "(>= 0; until then failing episodes restart as pure ones); 0 without both.")
      .field("verify_resolution", &NeuralPlannerOptions::verify_resolution,
             "0 = off; else a finer success check (rad, >= 1e-4) every returned path must also pass "
             "(failing segments: RRTConnect at it with fallback, else the episode fails).")
      .field("simplify", &NeuralPlannerOptions::simplify,
             "Shorten a solved (non-direct) path with OMPL's PathSimplifier (simplify_path) in the "
             "time left; off = the paper's algorithm.")
      .field("simplify_fallback", &NeuralPlannerOptions::simplify_fallback,
             "With fallback: shorten a solved path RRTConnect helped build (a segment it joined; "
             "not the whole-query last resort) as simplify does, even with simplify off; off = as joined.")
      .field("anytime", &NeuralPlannerOptions::anytime,
             "Restart after the last replanning round fails, until the time limit (SPEC 5.7); "
             "False: the paper's fixed rounds.")
      .field("corner_cuts", &NeuralPlannerOptions::corner_cuts,
             "Halvings per interior state of cut_corners on a path that passes at resolution, kept "
             "when the cut path passes the same checks (0..16; 0 = off, the paper's algorithm).")
      .field("shortcut_rounds", &NeuralPlannerOptions::shortcut_rounds,
             "Rounds of shortcut_path (OMPL's shortcutting on the sphere cover) on a solved path the "
             "network built, kept when it passes the same checks (0..64; 0 = off, the paper's algorithm).")
      .field("proposals", &NeuralPlannerOptions::proposals, "Proposals per sampler call (1..1024).")
      .field("encoder_dropout", &NeuralPlannerOptions::encoder_dropout,
             "Dropout in the sampler's obstacle encoder (True: the paper's sampler). False: the encoder's "
             "expected output, computed once per plan by the native engine; dropout stays on in the rest "
             "of the network. A sampler without an encoder (KG-Planner) fails the plan on False.")
      .field("time_limit", &NeuralPlannerOptions::time_limit, "Wall-clock seconds of the whole call (> 0).")
      .field("seed", &NeuralPlannerOptions::seed, "None or an integer in [0, 2**32).")
      .field("obstacles", &NeuralPlannerOptions::obstacles,
             "(n, 6) boxes [cx, cy, cz, L, W, H] the sampler sees; None = every box of the scene.")
      .finish()
      .def("validate", [](const NeuralPlannerOptions& o) { validate(o); },
           "Raises ValueError naming the first field out of range.");

  m.def("feature_count", [](const std::string& kind) { return feature_count(parse_feature_kind(kind, "kind")); },
        py::arg("kind"), "Node features per joint: 16 ('full'), 6 ('relaxed') or 0 ('none').");
  m.def(
      "node_features",
      [](const Robot& robot, const py::object& q, const py::object& q_goal, const std::string& kind) {
        const FeatureKind k = parse_feature_kind(kind, "kind");
        RowMatrix a = to_config(q, robot.dof(), "q").transpose();
        RowMatrix b = to_config(q_goal, robot.dof(), "q_goal").transpose();
        py::array_t<float> batch = features_array(robot, k, a, b);
        return batch.attr("reshape")(robot.dof(), feature_count(k));
      },
      py::arg("robot"), py::arg("q"), py::arg("q_goal"), py::arg("kind") = "full",
      R"doc(The (dof, F) float32 node features of state q towards q_goal (SPEC.md section 4), the
same definition the neural planner feeds its sampler. kind "full" (F = 16): joint-origin position
x_t (3), x_goal (3), |x_goal - x_t| (3), ||x_goal - x_t|| (1), sin q_t, cos q_t, sin q_goal,
cos q_goal, |sin q_goal - sin q_t|, |cos q_goal - cos q_t|; "relaxed" (F = 6): the six angle
terms; "none" (F = 0).)doc");
  m.def(
      "node_features_batch",
      [](const Robot& robot, const py::object& q, const py::object& q_goal, const std::string& kind) {
        const FeatureKind k = parse_feature_kind(kind, "kind");
        const RowMatrix a = to_matrix(q, robot.dof(), "q");
        RowMatrix b;
        if (as_array(q_goal, "q_goal").ndim() == 1)
          b = to_config(q_goal, robot.dof(), "q_goal").transpose();
        else
          b = to_matrix(q_goal, robot.dof(), "q_goal");
        if (b.rows() != 1 && b.rows() != a.rows())
          throw py::value_error("q_goal: expected shape (" + std::to_string(a.rows()) + ", " +
                                std::to_string(robot.dof()) + ") or (" + std::to_string(robot.dof()) +
                                ",), got (" + std::to_string(b.rows()) + ", " +
                                std::to_string(robot.dof()) + ")");
        return features_array(robot, k, a, b);
      },
      py::arg("robot"), py::arg("q"), py::arg("q_goal"), py::arg("kind") = "full",
      "(N, dof, F) float32 node features of (N, dof) states towards (N, dof) goals (or one (dof,) "
      "goal for all); see node_features.");
  m.def(
      "contract_path",
      [](const CollisionChecker& c, const py::object& path, const py::object& resolution) {
        const RowMatrix p = to_matrix(path, c.robot().dof(), "path", 1);
        const double r = to_double(resolution, "resolution");
        RowMatrix out;
        {
          py::gil_scoped_release release;
          out = contract_path(c, p, r);
        }
        return to_numpy(out);
      },
      py::arg("checker"), py::arg("path"), py::arg("resolution") = 0.05,
      R"doc(Lazy states contraction: from each kept waypoint, jump to the farthest later waypoint
it reaches collision-free at `resolution` and drop those between. Keeps both ends, never
lengthens the path and never makes a valid path invalid.)doc");
  m.def(
      "cut_corners",
      [](const CollisionChecker& c, const py::object& path, const py::object& resolution, const py::object& halvings,
         const py::object& verify_resolution) {
        const RowMatrix p = to_matrix(path, c.robot().dof(), "path", 1);
        const double r = to_double(resolution, "resolution");
        const int k = to_int(halvings, "halvings");
        const double v = to_double(verify_resolution, "verify_resolution");
        RowMatrix out;
        {
          py::gil_scoped_release release;
          out = cut_corners(c, p, r, k, v);
        }
        return to_numpy(out);
      },
      py::arg("checker"), py::arg("path"), py::arg("resolution") = 0.05, py::arg("halvings") = 3,
      py::arg("verify_resolution") = 0.0,
      R"doc(Corner cutting: each interior waypoint v (neighbours a, b on the path as cut so far) is
replaced by v + t (a - v) and v + t (b - v) for the largest t of 1/2, 1/4, ..., 2**-halvings whose
segment passes checker.check_motion_conservative at `resolution` (and at `verify_resolution` where
finer; 0 = off): clear of the sphere cover itself, so a cut that would graze an obstacle is tried
smaller. Keeps
both ends, never lengthens the path and checks every segment it adds; the other segments lie on
the old ones but interpolate other states (check_path the result where that matters; the neural
planner's `corner_cuts` does). ValueError naming `halvings` outside [1, 16] or a bad resolution.)doc");
  m.def(
      "drop_invalid_states",
      [](const CollisionChecker& c, const py::object& path) {
        const RowMatrix p = to_matrix(path, c.robot().dof(), "path", 1);
        RowMatrix out;
        {
          py::gil_scoped_release release;
          out = drop_invalid_states(c, p);
        }
        return to_numpy(out);
      },
      py::arg("checker"), py::arg("path"),
      "The waypoints of `path` that are valid states (the first and last always kept).");
  m.def(
      "plan_neural",
      [](const CollisionChecker& checker, const py::object& start, const py::object& goal,
         const py::object& sampler, const py::object& options, const std::string& feature_kind,
         const py::object& max_obstacles, const py::kwargs& kwargs) {
        const int dof = checker.robot().dof();
        const Config s = to_config(start, dof, "start");
        const Config g = to_config(goal, dof, "goal");
        if (py::isinstance<NativeSampler>(sampler)) {
          // The native backend: the whole plan runs without the GIL.
          NativeSampler& native = sampler.cast<NativeSampler&>();
          const NeuralPlannerOptions o = planner_options<NeuralPlannerOptions>(options, kwargs);
          return interruptible([&] { return plan_neural(checker, s, g, native, o); });
        }
        if (!PyCallable_Check(sampler.ptr()))
          throw py::value_error("sampler: expected a callable (node_features, q, q_target, "
                                "obstacles, obstacle_mask, seed) -> (B, dof) array");
        const int slots = static_cast<int>(to_integer(max_obstacles, "max_obstacles", 0, kMaxSamplerObstacles));
        const NeuralPlannerOptions o = planner_options<NeuralPlannerOptions>(options, kwargs);
        PythonSampler backend(sampler, parse_feature_kind(feature_kind), slots);
        // A sampler's own KeyboardInterrupt/SystemExit is raised again, else the signal's.
        return interruptible([&] { return plan_neural(checker, s, g, backend, o); },
                             [&] { backend.rethrow_interrupt(); });
      },
      py::arg("checker"), py::arg("start"), py::arg("goal"), py::arg("sampler"),
      py::arg("options") = py::none(), py::kw_only(), py::arg("feature_kind") = "full",
      py::arg("max_obstacles") = 0,
      R"doc(The bidirectional neural planner (SPEC.md section 5) with a NativeSampler (the whole
call then runs without the GIL; feature_kind and max_obstacles come from the model) or a Python sampler callable
`sampler(node_features, q, q_target, obstacles, obstacle_mask, seed) -> (B, dof)` (float32 numpy
in, see docs/sampler_contract.md; with encoder_dropout=False in the options it is also passed the
keyword `encoder_dropout=False`). `options` is a NeuralPlannerOptions, or its fields are given
as keywords (not both); feature_kind and max_obstacles describe the sampler (0 = any count of
boxes). Runs with the GIL released; the GIL is taken only around each sampler call. Returns a
PlanResult; when the sampler failed its status is "failed", stats["sampler_error"] is a
SamplerErrorKind value and result.message says why. A sampler raising KeyboardInterrupt or SystemExit (a BaseException that is
not an Exception) ends the call with that exception instead. Use simpnet.neural.plan_neural for TorchScript files.)doc");
}

}  // namespace simpnet::bindings
