# deploy: what `cmake --install` puts where Debian expects it (merged /usr, prefix /usr):
#   /usr/sbin/compassd                            the daemon (component daemon)
#   /usr/bin/compass-sim, compass-pki             what the daemon runs or its operator sets up with (daemon)
#   /usr/bin/compass-*                            the clients (component tools)
#   /lib/systemd/system/compassd.service          unit (paths filled in for the install prefix)
#   /usr/lib/sysusers.d/compassd.conf             the compassd user, in dialout
#   /lib/udev/rules.d/70-compassd.rules           stable /dev/compass/... names, ModemManager off
#   /etc/compassd/compassd.toml                   example configuration (prefix /usr: /etc; else PREFIX/etc)
#   /usr/share/compassd/cyclonedds/{lan,loopback}.xml   Cyclone DDS profiles
#   /usr/share/doc/compassd/README.md
# (/lib and /etc for prefix /usr, PREFIX/lib and PREFIX/etc otherwise.)
# A staged install (`cmake --install build --prefix STAGE`) puts all of it under STAGE, with the
# unit's ExecStart pointing into STAGE (tests/deploy runs systemd-analyze verify on it).
# Each file belongs to an install component, which is the .deb it lands in (cmake/CompassPackaging):
# daemon -> compassd, tools -> compass-tools (also the default for any install() without one),
# dev -> libcompass-dev (idl/).
include(GNUInstallDirs)

set(compass_daemon_programs compass-sim compass-pki)
set(compass_tool_programs compass-echo compass-replay compass-ctl compass-decode compass-top compass-record
    compass-calibrate compass-eval compass-web)
if(TARGET compassd)
  install(TARGETS compassd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR} COMPONENT daemon)
  set_property(GLOBAL APPEND PROPERTY COMPASS_INSTALLED_PROGRAMS compassd)  # tests/deploy builds them first
endif()
foreach(component IN ITEMS daemon tool)
  foreach(program IN LISTS compass_${component}_programs)
    if(TARGET ${program})
      string(REPLACE tool tools install_component ${component})
      install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${install_component})
      set_property(GLOBAL APPEND PROPERTY COMPASS_INSTALLED_PROGRAMS ${program})
    endif()
  endforeach()
endforeach()

install(FILES sysusers.d/compassd.conf DESTINATION lib/sysusers.d COMPONENT daemon)
install(FILES cyclonedds/lan.xml cyclonedds/loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/compassd/cyclonedds
        COMPONENT daemon)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/compassd COMPONENT daemon)

# The unit, the udev rule and /etc depend on the prefix given at install time, so they are written then.
install(CODE "set(COMPASSD_DEPLOY_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")" COMPONENT daemon)
install(SCRIPT install_configured.cmake COMPONENT daemon)
