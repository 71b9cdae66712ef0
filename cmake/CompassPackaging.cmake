# CPack: three Debian packages, one per install component (`cmake --build build --target package`
# writes build/compassd_*.deb, build/compass-tools_*.deb, build/libcompass-dev_*.deb).
#   daemon -> compassd        compassd, compass-sim, compass-pki, unit, sysusers, udev rule, profiles,
#                             /etc/compassd/compassd.toml (a conffile), maintainer scripts in deploy/debian
#   tools  -> compass-tools   the DDS clients; every install() without a COMPONENT lands here
#   dev    -> libcompass-dev  IDL, C headers <compass/...>, libcompass-idl.a, CMake and pkg-config files
# Dependencies on shared libraries come from dpkg-shlibdeps over the stripped binaries.
include(GNUInstallDirs)

set(compass_debian_dir ${CMAKE_SOURCE_DIR}/deploy/debian)

# The Debian revision comes from the top entry of deploy/debian/changelog, which must be this version.
file(STRINGS ${compass_debian_dir}/changelog changelog_top LIMIT_COUNT 1)
if(NOT changelog_top MATCHES "^compassd \\(([^-]+)-([^)]+)\\)")
  message(FATAL_ERROR "deploy/debian/changelog: first line is not \"compassd (VERSION-REVISION) ...\": ${changelog_top}")
endif()
if(NOT CMAKE_MATCH_1 STREQUAL PROJECT_VERSION)
  message(FATAL_ERROR "deploy/debian/changelog: top entry is ${CMAKE_MATCH_1}, the project is ${PROJECT_VERSION}: "
                      "add a changelog entry for ${PROJECT_VERSION}")
endif()
set(compass_debian_revision ${CMAKE_MATCH_2})

# Each package carries the copyright and the changelog (gzip -9n: lintian wants maximal, reproducible).
set(compass_changelog_gz ${CMAKE_BINARY_DIR}/deploy/changelog.Debian.gz)
execute_process(COMMAND gzip -9nc ${compass_debian_dir}/changelog OUTPUT_FILE ${compass_changelog_gz}
                RESULT_VARIABLE gzip_rc)
if(NOT gzip_rc EQUAL 0)
  message(FATAL_ERROR "gzip of deploy/debian/changelog failed: ${gzip_rc}")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${compass_debian_dir}/changelog)
foreach(pair IN ITEMS daemon:compassd tools:compass-tools dev:libcompass-dev)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 component)
  list(GET pair 1 package)
  install(FILES ${compass_debian_dir}/copyright ${compass_changelog_gz}
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${package} COMPONENT ${component})
endforeach()

set(COMPASS_PACKAGE_MAINTAINER "compassd maintainers <maintainers@compassd.invalid>" CACHE STRING
    "Maintainer field of the .deb packages")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME compassd)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "compassd")
set(CPACK_PACKAGE_CONTACT "${COMPASS_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)   # the install script writes /etc and /lib beside the /usr prefix
set(CPACK_STRIP_FILES ON)
set(CPACK_PRE_BUILD_SCRIPTS ${CMAKE_SOURCE_DIR}/cmake/CompassCompressManPages.cmake)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL daemon tools dev)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE ${compass_debian_revision})
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS OFF)

set(CPACK_DEBIAN_DAEMON_PACKAGE_NAME compassd)
set(CPACK_DEBIAN_DAEMON_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_DAEMON_PACKAGE_DEPENDS passwd)  # useradd on a Debian without systemd-sysusers
set(CPACK_DEBIAN_DAEMON_PACKAGE_RECOMMENDS "compass-tools, systemd, udev")
set(CPACK_DEBIAN_DAEMON_PACKAGE_CONTROL_EXTRA
    ${compass_debian_dir}/conffiles ${compass_debian_dir}/postinst ${compass_debian_dir}/prerm
    ${compass_debian_dir}/postrm)
set(CPACK_DEBIAN_DAEMON_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_COMPONENT_DAEMON_DESCRIPTION
"compass daemon: serial links of 9-axis compasses republished over DDS
compassd owns the serial links to one or more electronic compasses
(magnetometer, IMU, barometer), decodes their CRC-framed stream, runs
its own sensor fusion, cross-checks it against the device and
republishes attitude, raw-sensor, environment and status topics over
Cyclone DDS, optionally as ROS 2 messages. It runs as a systemd service
(Type=notify, watchdog, hardened) under its own user; udev gives each
compass a stable name under /dev/compass/. compass-sim simulates
compasses on ptys for compassd --simulate.")

set(CPACK_DEBIAN_TOOLS_PACKAGE_NAME compass-tools)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SECTION utils)
set(CPACK_DEBIAN_TOOLS_PACKAGE_SUGGESTS compassd)
set(CPACK_COMPONENT_TOOLS_DESCRIPTION
"command-line clients of compassd: watch, record, replay, calibrate, evaluate
DDS programs that subscribe to compassd's topics like any other
participant, so they see every compassd on the domain: compass-echo
prints samples, compass-top and compass-web show the fleet live,
compass-replay plays back the raw captures compassd records,
compass-decode reads them, compass-ctl sends commands,
compass-calibrate fits a calibration, compass-eval measures accuracy.")

set(CPACK_DEBIAN_DEV_PACKAGE_NAME libcompass-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS cyclonedds-dev)
set(CPACK_COMPONENT_DEV_DESCRIPTION
"compassd's DDS types for C and C++ programs
The IDL of compassd's topics (attitude, raw sensors, environment,
status, calibration, commands) and the ROS 2 message twins, the C types
Cyclone DDS's idlc generates from it (headers under <compass/...>,
static library libcompass-idl.a), a CMake package (find_package(compass
CONFIG), target compass::idl) and a pkg-config file (compass-idl).")

include(CPack)
