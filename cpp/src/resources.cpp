#include "simpnet/resources.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>

#include "simpnet/types.h"

namespace simpnet {

std::vector<std::string> data_dirs() {
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("SIMPNET_DATA_DIR"); env && *env) dirs.emplace_back(env);
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&data_dirs), &info) && info.dli_fname) {
    const fs::path lib_dir = fs::absolute(info.dli_fname).parent_path();
    dirs.push_back(lib_dir.string());                                   // the Python package
    dirs.push_back((lib_dir.parent_path() / "share" / "simpnet").string());  // <prefix>/lib
    dirs.push_back((lib_dir.parent_path().parent_path() / "share" / "simpnet").string());
  }
  dirs.emplace_back(SIMPNET_INSTALL_DATA_DIR);
  dirs.emplace_back(SIMPNET_SOURCE_DATA_DIR);
  return dirs;
}

std::string find_data_file(const std::string& relative) {
  std::string searched;
  for (const auto& dir : data_dirs()) {
    const auto candidate = std::filesystem::path(dir) / relative;
    std::error_code ec;
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate.string();
    searched += "\n  " + candidate.string();
  }
  throw FileNotFoundError("'" + relative + "' not found; searched (set SIMPNET_DATA_DIR to add a "
                          "directory):" + searched);
}

std::string version() { return SIMPNET_VERSION; }

}  // namespace simpnet
