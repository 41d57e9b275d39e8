#include "urdf_structure.h"

#include <tinyxml.h>

#include <map>
#include <stdexcept>
#include <vector>

namespace simpnet::detail {
namespace {

struct RawJoint {
  std::string name, parent, child;
};

std::string attribute(const TiXmlElement* element, const char* child, const char* name) {
  const TiXmlElement* e = child ? element->FirstChildElement(child) : element;
  const char* value = e ? e->Attribute(name) : nullptr;
  return value ? value : "";
}

[[noreturn]] void refuse(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}

}  // namespace

void check_urdf_structure(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (!robot) return;  // urdfdom refuses it as malformed

  std::map<std::string, int> links;  // name -> index
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    const std::string name = attribute(e, nullptr, "name");
    if (links.size() >= static_cast<std::size_t>(kMaxUrdfLinks))
      refuse(source, "more than " + std::to_string(kMaxUrdfLinks) + " links; at most " +
                         std::to_string(kMaxUrdfLinks) + " are accepted");
    if (!links.emplace(name, static_cast<int>(links.size())).second)
      refuse(source, "two links are named '" + name + "'; link names must be unique");
  }
  std::vector<RawJoint> joints;
  std::map<std::string, int> joint_names;
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    RawJoint j{attribute(e, nullptr, "name"), attribute(e, "parent", "link"), attribute(e, "child", "link")};
    if (joints.size() >= static_cast<std::size_t>(kMaxUrdfLinks))
      refuse(source, "more than " + std::to_string(kMaxUrdfLinks) + " joints; at most " +
                         std::to_string(kMaxUrdfLinks) + " are accepted");
    if (!joint_names.emplace(j.name, static_cast<int>(joints.size())).second)
      refuse(source, "two joints are named '" + j.name + "'; joint names must be unique");
    if (!links.count(j.parent))
      refuse(source, "joint '" + j.name + "' names parent link '" + j.parent +
                         "', which does not exist");
    if (!links.count(j.child))
      refuse(source, "joint '" + j.name + "' names child link '" + j.child +
                         "', which does not exist");
    joints.push_back(std::move(j));
  }

  // Each link has at most one parent joint; then a loop is a cycle of parent links.
  std::vector<int> parent_joint(links.size(), -1);
  for (int k = 0; k < static_cast<int>(joints.size()); ++k) {
    int& slot = parent_joint[links.at(joints[k].child)];
    if (slot >= 0)
      refuse(source, "link '" + joints[k].child + "' is the child of two joints, '" +
                         joints[slot].name + "' and '" + joints[k].name +
                         "'; a URDF must be a tree (kinematic loops are not supported)");
    slot = k;
  }
  std::vector<std::string> names(links.size());
  for (const auto& [name, index] : links) names[index] = name;
  int root = -1;
  for (int l = 0; l < static_cast<int>(links.size()); ++l)
    if (parent_joint[l] < 0) {
      if (root >= 0)
        refuse(source, "links '" + names[root] + "' and '" + names[l] +
                           "' both have no parent joint; a URDF has one root link");
      root = l;
    }
  enum : char { kUnseen, kOnPath, kDone };
  std::vector<char> state(links.size(), kUnseen);
  for (int start = 0; start < static_cast<int>(links.size()); ++start) {
    std::vector<int> path;  // start, its parent, its grandparent, ...
    int l = start;
    while (l >= 0 && state[l] == kUnseen) {
      state[l] = kOnPath;
      path.push_back(l);
      l = parent_joint[l] >= 0 ? links.at(joints[parent_joint[l]].parent) : -1;
    }
    if (l >= 0 && state[l] == kOnPath) {  // walked back onto this path: l's ancestors loop to l
      std::string loop = names[l];
      for (auto it = path.rbegin(); it != path.rend() && *it != l; ++it) loop += " -> " + names[*it];
      refuse(source, "kinematic loop through links " + loop + " -> " + names[l] +
                         " (joint '" + joints[parent_joint[l]].name +
                         "' closes it); a URDF must be a tree");
    }
    for (int p : path) state[p] = kDone;
  }
}

}  // namespace simpnet::detail
