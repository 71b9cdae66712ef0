// The partition a client writes its commands in on a secured domain: "id.<NAME>" for the identity
// its Cyclone profile carries (compass-pki puts NAME's certificate at DIR/NAME/identity.pem, and
// an operator's permissions allow command requests only in id.<NAME>). compassd reads the
// partition of a command's writer as the authenticated sender. Without a security profile there
// is no partition (the default one), as before.
#pragma once

#include <optional>
#include <string>

#include "bridge/dds/qos.hpp"

namespace compass::bridge {

// From a Cyclone configuration list (file:// URIs or inline XML): "id.NAME", or nothing.
std::optional<std::string> identity_partition(const std::string& cyclone_config);

// Adds the partition of $CYCLONEDDS_URI's identity (if any) to a command writer's QoS.
void apply_identity_partition(dds::Qos& qos);

}  // namespace compass::bridge
