#include "srdf.h"

#include <tinyxml.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "simpnet/types.h"

namespace simpnet::detail {
namespace {

std::string required(const TiXmlElement* e, const char* attribute, const std::string& source) {
  const char* value = e->Attribute(attribute);
  if (!value || !*value)
    throw std::invalid_argument("srdf: " + source + ": <" + e->ValueStr() + "> at line " +
                                std::to_string(e->Row()) + " has no '" + attribute +
                                "' attribute; expected a link name");
  return value;
}

}  // namespace

SrdfCollisions read_srdf_collisions(const std::string& srdf, std::string* text) {
  const auto first = srdf.find_first_not_of(" \t\r\n");
  const bool is_text = first != std::string::npos && srdf[first] == '<';
  std::string source = is_text ? "<SRDF text>" : "'" + srdf + "'";
  if (is_text) {
    *text = srdf;
  } else {
    std::ifstream in(srdf, std::ios::binary);
    if (!in) throw FileNotFoundError("srdf: no such file: '" + srdf + "'");
    std::ostringstream ss;
    ss << in.rdbuf();
    *text = ss.str();
  }
  TiXmlDocument doc;
  doc.Parse(text->c_str());
  if (doc.Error())
    throw std::invalid_argument("srdf: " + source + " is not well-formed XML: " + doc.ErrorDesc() +
                                " (line " + std::to_string(doc.ErrorRow()) + ")");
  const TiXmlElement* robot = doc.RootElement();
  if (!robot || robot->ValueStr() != "robot")
    throw std::invalid_argument("srdf: " + source + " has no <robot> root element; expected an SRDF");
  SrdfCollisions out;
  for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string& tag = e->ValueStr();
    if (tag == "disable_collisions")
      out.disabled.emplace_back(required(e, "link1", source), required(e, "link2", source));
    else if (tag == "enable_collisions")
      out.enabled.emplace_back(required(e, "link1", source), required(e, "link2", source));
    else if (tag == "disable_default_collisions")
      out.disabled_default.push_back(required(e, "link", source));
  }
  return out;
}

}  // namespace simpnet::detail
