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
#   /usr/share/man/man1/<program>.1, man5/compassd.toml.5   man pages (help2man from --help/--version; the
#                                                          configuration's page is written by hand)
# (/lib and /etc for prefix /usr, PREFIX/lib and PREFIX/etc otherwise.)
# A staged install (`cmake --install build --prefix STAGE`) puts all of it under STAGE, with the
# unit's ExecStart pointing into STAGE (tests/deploy runs systemd-analyze verify on it).
# Each file belongs to an install component, which is the .deb it lands in (cmake/CompassPackaging):
# daemon -> compassd, tools -> compass-tools (also the default for any install() without one),
# dev -> libcompass-dev (idl/).
include(GNUInstallDirs)

# Built programs only: compass-pki is a script, installed below.
set(compass_daemon_programs compass-sim)
set(compass_tool_programs compass-echo compass-replay compass-ctl compass-decode compass-top compass-calibrate
    compass-eval compass-web)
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

set(compass_programs compassd ${compass_daemon_programs} ${compass_tool_programs})

# One man page per program, made by help2man from its --help and --version (so it never disagrees
# with the program), plus the hand-written compassd.toml(5).
set(compass_program_summaries
  "compassd=serial links of 9-axis compasses republished over Cyclone DDS"
  "compass-echo=print compass samples from DDS"
  "compass-replay=play a compassd capture through a pty or to stdout"
  "compass-ctl=send commands to a compass through compassd"
  "compass-decode=decode a compassd protocol byte stream into JSON lines"
  "compass-sim=simulated compasses on ptys, stdout or TCP"
  "compass-top=live view of every compass on the DDS domain"
  "compass-calibrate=calibrate a compass through compassd"
  "compass-eval=accuracy evaluations of the compass estimators"
  "compass-web=web dashboard and Prometheus metrics of the compasses on the DDS domain")
find_program(HELP2MAN help2man)
set(man_pages)
if(HELP2MAN)
  foreach(program IN LISTS compass_programs)
    if(NOT TARGET ${program})
      continue()
    endif()
    set(summary "${program}")
    foreach(entry IN LISTS compass_program_summaries)
      if(entry MATCHES "^${program}=(.*)$")
        set(summary "${CMAKE_MATCH_1}")
      endif()
    endforeach()
    # A program that ships a written page beside its sources installs that one itself.
    get_target_property(program_dir ${program} SOURCE_DIR)
    if(EXISTS ${program_dir}/${program}.1)
      set_property(GLOBAL APPEND PROPERTY COMPASS_MAN_PAGES ${program_dir}/${program}.1)
      continue()
    endif()
    set(page ${CMAKE_BINARY_DIR}/man/${program}.1)
    set_property(GLOBAL APPEND PROPERTY COMPASS_MAN_PAGES ${page})
    add_custom_command(OUTPUT ${page}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man
      COMMAND ${CMAKE_COMMAND} -E env CYCLONEDDS_URI=file://${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds/loopback.xml
              ${HELP2MAN} --no-info --no-discard-stderr --section=1 --source=compassd
              "--name=${summary}" --include=${CMAKE_CURRENT_SOURCE_DIR}/man/see-also.h2m
              --output=${page} $<TARGET_FILE:${program}>
      DEPENDS ${program} ${CMAKE_CURRENT_SOURCE_DIR}/man/see-also.h2m
      COMMENT "man page ${program}.1"
      VERBATIM)
    list(APPEND man_pages ${page})
    set(man_component tools)
    if(program STREQUAL "compassd" OR program IN_LIST compass_daemon_programs)
      set(man_component daemon)
    endif()
    install(FILES ${page} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT ${man_component})
  endforeach()
  add_custom_target(man-pages ALL DEPENDS ${man_pages})
  set_property(GLOBAL APPEND PROPERTY COMPASS_INSTALLED_PROGRAMS man-pages)  # built before a staged install
else()
  message(STATUS "help2man not found: no man pages for the programs (tools/deps.sh installs it)")
endif()
install(FILES man/compassd.toml.5 DESTINATION ${CMAKE_INSTALL_MANDIR}/man5 COMPONENT daemon)

# compass-pki (the DDS Security keystore tool, a script over openssl) goes with the daemon, and into
# the build tree too so that tests run it from build/bin like the other programs.
install(PROGRAMS compass-pki DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT daemon)
configure_file(compass-pki ${CMAKE_BINARY_DIR}/bin/compass-pki COPYONLY)
install(FILES sysusers.d/compassd.conf DESTINATION lib/sysusers.d COMPONENT daemon)
install(FILES cyclonedds/lan.xml cyclonedds/loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/compassd/cyclonedds
        COMPONENT daemon)
install(FILES ${CMAKE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/compassd COMPONENT daemon)

# The unit, the udev rule and /etc depend on the prefix given at install time, so they are written then.
install(CODE "set(COMPASSD_DEPLOY_DIR \"${CMAKE_CURRENT_SOURCE_DIR}\")" COMPONENT daemon)
install(SCRIPT install_configured.cmake COMPONENT daemon)
