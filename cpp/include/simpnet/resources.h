#pragma once
// Where the shipped data (robots/*.urdf) lives.
#include <string>
#include <vector>

namespace simpnet {

/// The directories searched for shipped data, in order: $SIMPNET_DATA_DIR; next to the loaded
/// library (the Python package layout: <dir>/robots); <libdir>/../share/simpnet (an installed
/// tree); the configured install prefix; the source tree it was built from.
std::vector<std::string> data_dirs();
/// The first existing `<dir>/<relative>` over data_dirs(); throws FileNotFoundError listing the
/// places searched.
std::string find_data_file(const std::string& relative);
/// The library version (CMake's project version).
std::string version();

}  // namespace simpnet
