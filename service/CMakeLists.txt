# service: compassd. compass_service_base holds everything that needs no protocol and no DDS
# (configuration, links, clock model, systemd), so it is unit-tested on its own. The capture format
# is bridge/capture (compass_capture), shared with compass-replay.
add_library(compass_service_base STATIC
  config.cpp
  nmea_sentence.cpp
  device_defaults.cpp
  clock_model.cpp
  systemd_notify.cpp
  tty_open.cpp
  link.cpp
  tty_reader.cpp)
compass_warnings(compass_service_base)
target_include_directories(compass_service_base PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(compass_service_base PUBLIC BOOST_ASIO_NO_DEPRECATED)
target_link_libraries(compass_service_base PUBLIC PkgConfig::TOMLPP PkgConfig::SYSTEMD Threads::Threads)

# The device session: link + the bridge's link decoder + handshake/state machine, and the logger.
# No DDS entity: of compass_bridge it uses the LinkDecoder only.
add_library(compass_session STATIC device_session.cpp logging.cpp)
compass_warnings(compass_session)
target_link_libraries(compass_session PUBLIC compass_service_base compass_capture compass_bridge spdlog::spdlog)

# The daemon: sessions + pipelines (mapping, host fusion, cross-check, publishing) + DDS commands.
add_library(compass_daemon STATIC device_pipeline.cpp in_run_calibration.cpp daemon.cpp daemon_hotplug.cpp hotplug_watch.cpp simulation.cpp
  nmea_output.cpp nmea_sinks.cpp
  command_guard.cpp command_replies.cpp dds_log_sink.cpp dds_profile_check.cpp foreign_writer_watch.cpp
  log_limiter.cpp peer_device_names.cpp)
compass_warnings(compass_daemon)
target_link_libraries(compass_daemon PUBLIC compass_session compass_bridge compass_fusion nlohmann_json::nlohmann_json)

add_executable(compassd main.cpp)
compass_warnings(compassd)
target_link_libraries(compassd PRIVATE compass_daemon CLI11::CLI11 compass_version)
target_compile_definitions(compassd PRIVATE COMPASS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
