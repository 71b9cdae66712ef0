// What a Cyclone configuration (the list of file:// URIs and inline XML that $CYCLONEDDS_URI or
// [dds] profile holds) exposes compassd to: loopback only (every NetworkInterface is lo or
// 127.x / ::1, so only programs on this machine can reach it) and/or DDS Security (a Security
// section: authentication, access control, encryption). compassd executes commands from an
// unsecured domain only when it is loopback-only or the configuration explicitly allows it.
#pragma once

#include <string>
#include <vector>

namespace compass::service {

struct DdsExposure {
  bool loopback_only = false;
  bool secured = false;
  std::vector<std::string> unreadable;  // file:// URIs that could not be read (counted as not loopback)
};

// Splits the list (commas before "file://" or "<") and reads every file.
DdsExposure assess_cyclone_config(const std::string& uri_list);

// The profile of a keystore identity directory made by compass-pki: file://DIR/cyclonedds.xml.
std::string security_profile_uri(const std::string& identity_dir);

// The loopback-only profile as inline XML, for when deploy/cyclonedds/loopback.xml is not found.
const char* inline_loopback_profile();

}  // namespace compass::service
