# compass_bridge: the host library between the wire and DDS (see README.md). bridge/fusion/ (host
# fusion) is its own library in its folder, added below when present.
find_package(Boost 1.74 REQUIRED)  # header-only: Asio

add_library(compass_bridge STATIC
  bridge_domain.cpp
  command_mapping.cpp
  device_publisher.cpp
  duplicate_watch.cpp
  identity_partition.cpp
  link_decoder.cpp
  qos_profiles.cpp
  ros2_diagnostics.cpp
  ros2_twins.cpp
  sample_mapper.cpp)
target_include_directories(compass_bridge PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(compass_bridge PUBLIC compass_protocol compass_core_headers compass_idl CycloneDDS::ddsc Boost::headers
  nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(compass_bridge PROPERTIES POSITION_INDEPENDENT_CODE ON)
compass_warnings(compass_bridge)

compass_add_child_dirs()
