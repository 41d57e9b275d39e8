#pragma once
// Private: the exact-bytes keys of the caches of robot-derived data (the sphere cover, the free
// tables): two robots share an entry only when every byte their result depends on agrees.
#include <string>

#include "simpnet/shape.h"

namespace simpnet::detail {

template <typename T>
void append_bytes(std::string& key, const T& value) {
  key.append(reinterpret_cast<const char*>(&value), sizeof(value));
}

/// A shape's exact bytes: its type, pose and sizes, and a mesh's vertices and triangles.
inline void append_shape(std::string& key, const Shape& s) {
  append_bytes(key, s.type);
  append_bytes(key, s.center);
  append_bytes(key, s.orientation.coeffs());
  append_bytes(key, s.size);
  append_bytes(key, s.radius);
  append_bytes(key, s.length);
  if (s.mesh) {
    append_bytes(key, s.mesh->vertices.size());
    key.append(reinterpret_cast<const char*>(s.mesh->vertices.data()), s.mesh->vertices.size() * sizeof(Eigen::Vector3d));
    append_bytes(key, s.mesh->triangles.size());
    key.append(reinterpret_cast<const char*>(s.mesh->triangles.data()),
               s.mesh->triangles.size() * sizeof(s.mesh->triangles[0]));
  }
}

}  // namespace simpnet::detail
