// Reading a Cyclone configuration list for its exposure.
#include "service/dds_profile_check.hpp"

#include <fstream>
#include <regex>
#include <sstream>

namespace compass::service {

namespace {
std::vector<std::string> split_list(const std::string& list) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i] != ',') continue;
    std::size_t j = i + 1;
    while (j < list.size() && (list[j] == ' ' || list[j] == '\t' || list[j] == '\n')) ++j;
    if (list.compare(j, 7, "file://") == 0 || (j < list.size() && list[j] == '<')) {
      parts.push_back(list.substr(start, i - start));
      start = j;
    }
  }
  parts.push_back(list.substr(start));
  return parts;
}

bool loopback_address(const std::string& a) { return a.rfind("127.", 0) == 0 || a == "::1" || a == "localhost"; }

std::string attribute(const std::string& element, const char* name) {
  const std::regex re(std::string("\\b") + name + "\\s*=\\s*\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(element, m, re) ? m[1].str() : std::string();
}
}  // namespace

DdsExposure assess_cyclone_config(const std::string& uri_list) {
  DdsExposure out;
  std::string xml;
  for (const auto& part : split_list(uri_list)) {
    if (part.rfind("file://", 0) == 0) {
      std::ifstream in(part.substr(7));
      if (!in) {
        out.unreadable.push_back(part);
        continue;
      }
      std::ostringstream text;
      text << in.rdbuf();
      xml += text.str();
    } else {
      xml += part;
    }
  }
  // Comments could hold example elements: drop them first.
  xml = std::regex_replace(xml, std::regex("<!--[\\s\\S]*?-->"), "");
  int interfaces = 0;
  bool only_loopback = true;
  const std::regex iface("<NetworkInterface\\b[^>]*>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), iface); it != std::sregex_iterator(); ++it) {
    const std::string e = it->str();
    ++interfaces;
    const std::string name = attribute(e, "name"), address = attribute(e, "address");
    const bool lo = name == "lo" || loopback_address(address);
    if (!lo || attribute(e, "autodetermine") == "true") only_loopback = false;
  }
  // The older form: <NetworkInterfaceAddress>lo</NetworkInterfaceAddress>.
  const std::regex old_form("<NetworkInterfaceAddress>\\s*([^<\\s]*)\\s*</NetworkInterfaceAddress>");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), old_form); it != std::sregex_iterator(); ++it) {
    ++interfaces;
    const std::string v = (*it)[1].str();
    if (v != "lo" && !loopback_address(v)) only_loopback = false;
  }
  out.loopback_only = interfaces > 0 && only_loopback && out.unreadable.empty();
  out.secured = std::regex_search(xml, std::regex("<(DDS)?Security\\b[^>]*>[\\s\\S]*<Authentication\\b"));
  return out;
}

std::string security_profile_uri(const std::string& identity_dir) {
  std::string dir = identity_dir;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return "file://" + dir + "/cyclonedds.xml";
}

const char* inline_loopback_profile() {
  return "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";
}

}  // namespace compass::service
