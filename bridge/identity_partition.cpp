// Reading the identity certificate's directory name out of a Cyclone profile.
#include "bridge/identity_partition.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace compass::bridge {

namespace {
std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

std::optional<std::string> identity_partition(const std::string& cyclone_config) {
  // The list's files, read in order; inline XML as it is.
  std::string xml;
  const std::regex file_uri("file://([^,<]+)");
  for (auto it = std::sregex_iterator(cyclone_config.begin(), cyclone_config.end(), file_uri);
       it != std::sregex_iterator(); ++it) {
    xml += read_all((*it)[1].str());
  }
  xml += cyclone_config;
  const std::regex cert("<IdentityCertificate>\\s*(file://)?([^<\\s]+)\\s*</IdentityCertificate>");
  std::smatch m;
  if (!std::regex_search(xml, m, cert)) return std::nullopt;
  const std::string name = std::filesystem::path(m[2].str()).parent_path().filename().string();
  if (name.empty()) return std::nullopt;
  return "id." + name;
}

void apply_identity_partition(dds::Qos& qos) {
  const char* env = std::getenv("CYCLONEDDS_URI");
  if (env == nullptr) return;
  if (const auto p = identity_partition(env)) dds_qset_partition1(qos.get(), p->c_str());
}

}  // namespace compass::bridge
