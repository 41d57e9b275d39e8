#pragma once
// Private: where a URDF's <mesh filename> lives on disk.
#include <map>
#include <string>

namespace simpnet::detail {

/// What a mesh filename may be resolved against.
struct MeshPathRoots {
  /// Relative and absolute paths (and file://) are read only when this is set: the URDF file's
  /// folder for from_urdf, the caller's base_dir for from_urdf_string (empty: text reads no files).
  std::string base_dir;
  /// package://NAME/REST -> package_dirs[NAME]/REST.
  std::map<std::string, std::string> package_dirs;
};

/// The file `filename` names. `package://NAME/REST`: NAME must be in roots.package_dirs, REST a
/// relative path that stays inside that folder (no ".." leading out of it). `file:///ABS` and
/// `/ABS`: that file. Anything else without a scheme: relative to roots.base_dir. Throws
/// std::invalid_argument, the message starting with `context`, naming the filename: an unknown
/// package, a package path leading outside its folder, another URI scheme, an empty name, or a
/// file path when roots.base_dir is empty.
std::string resolve_mesh_path(const std::string& filename, const MeshPathRoots& roots,
                              const std::string& context);

}  // namespace simpnet::detail

namespace simpnet::detail {

/// Throws std::invalid_argument naming `package_dirs` unless every name is non-empty and free of
/// '/', and every folder is an existing directory.
void check_package_dirs(const std::map<std::string, std::string>& package_dirs);

}  // namespace simpnet::detail
