// [device_defaults]: one table of [[device]] keys applied to every device that does not set them,
// merged at the TOML level before a device is parsed, so every device key (present and future) can
// have a default without the device parser knowing about defaults. "{name}" in a default string
// becomes the device's name.
#pragma once

#include <string>
#include <string_view>
#include <toml++/toml.h>

namespace compass::service {

// Keys that belong to one device only and are never taken from [device_defaults].
inline constexpr std::string_view kPerDeviceOnlyKeys[] = {"name", "port", "device_id"};

// Moves every key of `defaults` that `device` lacks into `device` (sub-tables merged key by key) and
// replaces "{name}" by `name` in the strings it moved. `defaults` is consumed: give each device its
// own freshly parsed copy. Moving, not copying, keeps the nodes' source positions (toml++ drops them
// on copy), so an error in a default still points at its line in [device_defaults].
void take_device_defaults(toml::table& device, toml::table& defaults, const std::string& name);

}  // namespace compass::service
