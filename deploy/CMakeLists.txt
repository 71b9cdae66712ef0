# deploy: what `cmake --install` puts where Debian expects it (merged /usr, prefix /usr):
#   /usr/bin/compassd, compass-*                  executables (compass-pki: a script over openssl)
#   /usr/lib/systemd/system/compassd.service      unit (paths filled in for the install prefix)
#   /usr/lib/sysusers.d/compassd.conf             the compassd user, in dialout
#   /usr/lib/udev/rules.d/70-compassd.rules       stable /dev/compass/... names, ModemManager off
#   /etc/compassd/compassd.toml                   example configuration (prefix /usr: /etc; else PREFIX/etc)
#   /usr/share/compassd/cyclonedds/{lan,loopback}.xml   Cyclone DDS profiles
#   /usr/share/doc/compassd/README.md
# A staged install (`cmake --install build --prefix STAGE`) puts all of it under STAGE, with the
# unit's ExecStart pointing into STAGE (tests/deploy runs systemd-analyze verify on it).
include(GNUInstallDirs)

set(compass_programs compassd compass-echo compass-replay compass-ctl compass-decode compass-sim
    compass-top compass-record compass-calibrate compass-eval compass-web)
foreach(program IN LISTS compass_programs)
  if(TARGET ${program})
    install(TARGETS ${program} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    set_property(GLOBAL APPEND PROPERTY COMPASS_INSTALLED_PROGRAMS ${program})  # tests/deploy builds them first
  endif()
endforeach()

# compass-pki (the DDS Security keystore tool, a script over openssl) beside the programs, in the
# build tree too so that tests run it from build/bin like the others.
install(PROGRAMS compass-pki DESTINATION ${CMAKE_INSTALL_BINDIR})
configure_file(compass-pki ${CMAKE_BINARY_DIR}/bin/compass-pki COPYONLY)
install(FILES sysusers.d/compassd.conf DESTINATION lib/sysusers.d)
install(FILES udev/70-compassd.rules DESTINATION lib/udev/rules.d)
install(FILES cyclonedds/lan.xml cyclonedds/loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/compassd/cyclonedds)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# The unit and /etc depend on the prefix given at install time, so they are written then.
install(CODE "set(COMPASSD_DEPLOY_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")")
install(SCRIPT install_configured.cmake)
