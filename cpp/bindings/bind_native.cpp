#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "arrays.h"
#include "simpnet/native_sampler.h"

namespace simpnet::bindings {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `obj` as a C-contiguous float32 array of `ndim` dimensions whose extents equal `want` where
// want[i] >= 0; ValueError naming the argument otherwise.
FloatArray float_array(const py::handle& obj, std::vector<py::ssize_t> want, const char* name, const char* expected) {
  FloatArray a;
  try {
    a = FloatArray::ensure(obj);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(std::string(name) + ": expected a float array of shape " + expected);
  bool ok = a.ndim() == static_cast<py::ssize_t>(want.size());
  for (std::size_t i = 0; ok && i < want.size(); ++i) ok = want[i] < 0 || a.shape(i) == want[i];
  if (!ok) throw py::value_error(std::string(name) + ": expected shape " + expected + ", got " + shape_of(a));
  return a;
}

}  // namespace

void bind_native(py::module_& m) {
  py::class_<NativeSampler>(m, "NativeSampler", R"doc(The core's native float32 engine for a sampler
exported by `simpnet export` (the .simpnet file beside the TorchScript file; docs/native_format.md):
SIMPNet (concat or tokens obstacle encoder), RelaxedFK-SIMPNet, MPNet, KG-Planner. No Python, no
GIL and no libtorch while it runs. `dropout=True` (the default) is the stochastic sampler: masks
are drawn from a generator seeded by each call's seed, so a seed gives the same output every time;
`dropout=False` is the deterministic network (torch's eval mode). Thread-safe.)doc")
      .def(py::init([](const std::string& path, bool dropout) { return NativeSampler::load(path, dropout); }),
           py::arg("path"), py::arg("dropout") = true,
           "Loads a native sampler file; FileNotFoundError when it cannot be opened, ValueError for a "
           "file that is not one (wrong magic, version, checksum, truncated, bad sizes or tensors).")
      .def_property_readonly("planner", [](const NativeSampler& s) { return s.info().planner; })
      .def_property_readonly("obstacle_encoder", [](const NativeSampler& s) { return s.info().obstacle_encoder; })
      .def_property_readonly("feature_kind",
                             [](const NativeSampler& s) { return std::string(to_string(s.feature_kind())); })
      .def_property_readonly("robot", [](const NativeSampler& s) { return s.info().robot; })
      .def_property_readonly("dof", [](const NativeSampler& s) { return s.info().dof; })
      .def_property_readonly("max_obstacles", &NativeSampler::max_obstacles,
                             "Box slots the model expects (0 = any count).")
      .def_property_readonly("dropout_probability", [](const NativeSampler& s) { return s.info().dropout; })
      .def_property_readonly("dropout", &NativeSampler::dropout, "Whether dropout is on at inference.")
      .def_property_readonly("has_obstacle_encoder", &NativeSampler::has_obstacle_encoder,
                             "Whether the network has an obstacle encoder (encoder_dropout applies; "
                             "False for KG-Planner, whose boxes are graph nodes).")
      .def_property_readonly("parameters", [](const NativeSampler& s) { return s.info().parameters; },
                             "Floats in the file (weights and normalisation buffers).")
      .def(
          "__call__",
          [](NativeSampler& s, const py::object& node_features, const py::object& q, const py::object& q_target,
             const py::object& obstacles, const py::object& obstacle_mask, std::optional<std::uint64_t> seed,
             bool encoder_dropout) {
            const py::ssize_t dof = s.info().dof, f = feature_count(s.feature_kind());
            FloatArray qa = float_array(q, {-1, dof}, "q", "(B, dof)");
            const py::ssize_t b = qa.shape(0);
            if (b < 1) throw py::value_error("q: expected at least one row");
            FloatArray ta = float_array(q_target, {b, dof}, "q_target", "(B, dof)");
            FloatArray fa = float_array(node_features, {b, dof, f}, "node_features", "(B, dof, F)");
            FloatArray oa = float_array(obstacles, {b, -1, 6}, "obstacles", "(B, n_obs, 6)");
            const py::ssize_t n = oa.shape(1);
            py::array_t<bool, py::array::c_style | py::array::forcecast> ma;
            try {
              ma = py::array_t<bool, py::array::c_style | py::array::forcecast>::ensure(obstacle_mask);
            } catch (const py::error_already_set&) {
            }
            if (!ma || ma.ndim() != 2 || ma.shape(0) != b || ma.shape(1) != n)
              throw py::value_error("obstacle_mask: expected a bool array of shape (B, n_obs)");
            std::vector<std::uint8_t> mask(static_cast<std::size_t>(b * n));
            for (py::ssize_t i = 0; i < b * n; ++i) mask[i] = ma.data()[i] ? 1 : 0;
            SamplerQuery query;
            query.batch = static_cast<int>(b);
            query.dof = static_cast<int>(dof);
            query.features = static_cast<int>(f);
            query.obstacles = static_cast<int>(n);
            query.node_features = fa.data();
            query.q = qa.data();
            query.q_target = ta.data();
            query.boxes = oa.data();
            query.mask = mask.data();
            query.encoder_dropout = encoder_dropout;
            if (seed) {
              query.seed = *seed;
            } else {
              std::random_device device;
              query.seed = (static_cast<std::uint64_t>(device()) << 32) ^ device();
            }
            py::array_t<float> out({b, dof});
            float* data = out.mutable_data();
            {
              py::gil_scoped_release release;
              try {
                s.propose(query, data);
              } catch (const SamplerError& e) {
                throw std::invalid_argument(e.what());
              }
            }
            return out;
          },
          py::arg("node_features"), py::arg("q"), py::arg("q_target"), py::arg("obstacles"),
          py::arg("obstacle_mask"), py::arg("seed") = py::none(), py::kw_only(), py::arg("encoder_dropout") = true,
          R"doc(Proposals (B, dof) float32, radians, for the sampler contract's inputs (docs/sampler_contract.md):
node_features (B, dof, F), q and q_target (B, dof), obstacles (B, n_obs, 6), obstacle_mask (B, n_obs)
bool. `seed` seeds this call's dropout (None: a random seed). `encoder_dropout=False`: the obstacle encoder
without dropout, computed once and reused while the boxes stay the same (ValueError on a sampler without
an encoder). Runs without the GIL. ValueError for
shapes that do not fit the model (a concat model takes at most max_obstacles boxes).)doc")
      .def("__repr__", [](const NativeSampler& s) {
        return "<NativeSampler " + s.info().planner + " (" + s.info().obstacle_encoder + ", " +
               to_string(s.feature_kind()) + ", dof " + std::to_string(s.info().dof) + ")>";
      });
}

}  // namespace simpnet::bindings
