#include "mesh_path.h"

#include <filesystem>
#include <stdexcept>

namespace simpnet::detail {
namespace fs = std::filesystem;

std::string resolve_mesh_path(const std::string& filename, const MeshPathRoots& roots,
                              const std::string& context) {
  const std::string where = context + "mesh '" + filename + "': ";
  if (filename.empty()) throw std::invalid_argument(context + "a <mesh> has an empty filename");
  if (filename.find('\0') != std::string::npos)
    throw std::invalid_argument(context + "a <mesh> filename holds a NUL character");
  const std::string package = "package://", file = "file://";
  if (filename.compare(0, package.size(), package) == 0) {
    const std::string rest = filename.substr(package.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    if (name.empty() || slash == std::string::npos || slash + 1 == rest.size())
      throw std::invalid_argument(where + "expected package://NAME/PATH");
    const auto it = roots.package_dirs.find(name);
    if (it == roots.package_dirs.end()) {
      std::string known;
      for (const auto& [k, v] : roots.package_dirs) known += (known.empty() ? "'" : ", '") + k + "'";
      throw std::invalid_argument(where + "package '" + name + "' is not in package_dirs (" +
                                  (known.empty() ? std::string("none given") : "given: " + known) +
                                  "); pass package_dirs={'" + name + "': folder}");
    }
    // Lexically: REST must stay inside the package folder (a URDF naming
    // package://p/../../etc/x reads nothing outside the folders it was given).
    const fs::path relative = fs::path(rest.substr(slash + 1)).lexically_normal();
    if (relative.is_absolute() || relative.empty() || *relative.begin() == "..")
      throw std::invalid_argument(where + "leads outside package '" + name + "''s folder");
    return (fs::path(it->second) / relative).string();
  }
  std::string path = filename;
  if (filename.compare(0, file.size(), file) == 0) {
    path = filename.substr(file.size());
    if (path.empty() || path[0] != '/')
      throw std::invalid_argument(where + "expected file:///ABSOLUTE/PATH");
  } else if (filename.find("://") != std::string::npos) {
    throw std::invalid_argument(where + "expected package://, file:// or a file path");
  }
  if (roots.base_dir.empty())
    throw std::invalid_argument(where + "URDF text reads mesh files only when given base_dir "
                                "(package:// paths need package_dirs)");
  // A relative path is as trusted as the URDF that names it: "../meshes/x.stl" is common.
  return fs::path(path).is_absolute() ? path : (fs::path(roots.base_dir) / path).string();
}

}  // namespace simpnet::detail

namespace simpnet::detail {

void check_package_dirs(const std::map<std::string, std::string>& package_dirs) {
  for (const auto& [name, dir] : package_dirs) {
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
      throw std::invalid_argument("package_dirs: expected package names without '/', got '" +
                                  name + "'");
    std::error_code ec;
    if (dir.empty() || !std::filesystem::is_directory(dir, ec))
      throw std::invalid_argument("package_dirs: package '" + name + "' maps to '" + dir +
                                  "', which is not a folder");
  }
}

}  // namespace simpnet::detail
