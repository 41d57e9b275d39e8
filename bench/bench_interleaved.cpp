// Two configurations of the collision checker timed in one process, in alternating windows of a
// few milliseconds: two builds of libsimpnet_core (--a DIR, --b DIR: each loaded, with its own
// copy of interleaved_workloads, into a linker namespace of its own by dlmopen), two backends
// (--backend-a cover --backend-b fcl), or both. On a machine whose speed drifts within seconds
// (CPU steal, quota throttling), windows that alternate see the same machine, so the median of
// the per-round ratios is a ratio measured side by side; thread CPU time, not wall time.
//
//   build/dev/bench/bench_interleaved --backend-a cover --backend-b fcl --rounds 60
//   build/dev/bench/bench_interleaved --a /tmp/before --b build/dev/cpp --backend-a cover
//
// Workloads (complex workspace, UR5e): is_valid of 1024 uniform random states, of 1024 each
// side's checker finds valid and of 1024 it finds invalid; check_motion of 64 free 1 rad
// motions at 0.01 rad. Prints a table and, with --out, JSON (A/B < 1: A is faster).
#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "bench_commit.h"  // SIMPNET_GIT_COMMIT

namespace {

using Make = void* (*)(const char*);
using Time = double (*)(void*, int, int);

struct Side {
  Make make = nullptr;
  Time time = nullptr;
  void* handle = nullptr;
};

/// The workloads module in a new linker namespace, bound to `lib_dir`'s libsimpnet_core when
/// given (else the one it was linked against), on `backend`.
Side load(const std::string& lib_dir, const std::string& module, const std::string& backend) {
  Lmid_t namespace_id = LM_ID_NEWLM;
  if (!lib_dir.empty()) {
    const std::string lib = lib_dir + "/" SIMPNET_CORE_SONAME;
    void* core = dlmopen(LM_ID_NEWLM, lib.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!core || dlinfo(core, RTLD_DI_LMID, &namespace_id) != 0) {
      std::fprintf(stderr, "bench_interleaved: cannot load %s: %s\n", lib.c_str(), dlerror());
      std::exit(2);
    }
  }
  void* so = dlmopen(namespace_id, module.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!so) {
    std::fprintf(stderr, "bench_interleaved: cannot load %s: %s\n", module.c_str(), dlerror());
    std::exit(2);
  }
  Side side;
  side.make = reinterpret_cast<Make>(dlsym(so, "simpnet_interleaved_make"));
  side.time = reinterpret_cast<Time>(dlsym(so, "simpnet_interleaved_time"));
  if (!side.make || !side.time) {
    std::fprintf(stderr, "bench_interleaved: %s lacks the workload functions\n", module.c_str());
    std::exit(2);
  }
  side.handle = side.make(backend.c_str());
  if (!side.handle) std::exit(2);
  return side;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string a_dir, b_dir, backend_a = "cover", backend_b, out_path, module = SIMPNET_INTERLEAVED_MODULE;
  int rounds = 40;
  for (int i = 1; i < argc; i += 2) {
    const std::string key = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_interleaved: %s needs a value\n", key.c_str());
      return 2;
    }
    const std::string value = argv[i + 1];
    if (key == "--a") a_dir = value;
    else if (key == "--b") b_dir = value;
    else if (key == "--backend-a") backend_a = value;
    else if (key == "--backend-b") backend_b = value;
    else if (key == "--rounds") rounds = std::atoi(value.c_str());
    else if (key == "--out") out_path = value;
    else if (key == "--module") module = value;
    else {
      std::fprintf(stderr,
                   "bench_interleaved: unknown option %s (expected --a DIR, --b DIR, --backend-a NAME, --backend-b NAME, "
                   "--rounds N, --out FILE, --module PATH)\n",
                   key.c_str());
      return 2;
    }
  }
  if (rounds < 1) {
    std::fprintf(stderr, "bench_interleaved: --rounds: expected >= 1\n");
    return 2;
  }
  if (backend_b.empty()) backend_b = backend_a;
  Side side[2] = {load(a_dir, module, backend_a), load(b_dir, module, backend_b)};
  const char* names[] = {"is_valid_uniform", "is_valid_valid", "is_valid_invalid", "check_motion_free_1rad"};
  std::string json = std::string("{\"commit\": \"") + SIMPNET_GIT_COMMIT + "\", \"a\": {\"lib\": \"" +
                     (a_dir.empty() ? "built" : a_dir) + "\", \"backend\": \"" + backend_a + "\"}, \"b\": {\"lib\": \"" +
                     (b_dir.empty() ? "built" : b_dir) + "\", \"backend\": \"" + backend_b + "\"}, \"rounds\": " +
                     std::to_string(rounds) + ", \"workloads\": [";
  std::printf("A: %s on %s; B: %s on %s; %d rounds, microseconds per call (thread CPU time)\n", backend_a.c_str(),
              a_dir.empty() ? "this build" : a_dir.c_str(), backend_b.c_str(), b_dir.empty() ? "this build" : b_dir.c_str(),
              rounds);
  for (int set = 0; set < 4; ++set) {
    std::vector<double> a, b, ratio;
    for (int r = 0; r < rounds; ++r) {
      double t[2];
      const int first = r % 2;  // each side goes first in every other round
      t[first] = side[first].time(side[first].handle, set, 4);
      t[1 - first] = side[1 - first].time(side[1 - first].handle, set, 4);
      a.push_back(t[0]), b.push_back(t[1]), ratio.push_back(t[0] / t[1]);
    }
    const double a_min = *std::min_element(a.begin(), a.end()), b_min = *std::min_element(b.begin(), b.end());
    std::printf("%-24s A fastest %9.4f median %9.4f | B fastest %9.4f median %9.4f | A/B median of rounds %.3f\n",
                names[set], a_min, median(a), b_min, median(b), median(ratio));
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s\n  {\"workload\": \"%s\", \"a_fastest_us\": %.4f, \"a_median_us\": %.4f, \"b_fastest_us\": %.4f, "
                  "\"b_median_us\": %.4f, \"a_over_b_median\": %.4f}",
                  set ? "," : "", names[set], a_min, median(a), b_min, median(b), median(ratio));
    json += line;
  }
  json += "\n]}\n";
  if (!out_path.empty()) std::ofstream(out_path) << json;
  return 0;
}
