# Runs at install time (install(SCRIPT)): writes compassd.service with the paths of this install,
# the udev rule and the example configuration. Prefix /usr: /lib and /etc (where Debian 12's
# packages keep units and rules); any other prefix: PREFIX/lib and PREFIX/etc.
set(prefix "${CMAKE_INSTALL_PREFIX}")
if(prefix STREQUAL "/usr")
  set(etc "/etc")
  set(lib "/lib")
else()
  set(etc "${prefix}/etc")
  set(lib "${prefix}/lib")
endif()
set(COMPASSD_BIN "${prefix}/bin")
set(COMPASSD_SBIN "${prefix}/sbin")
set(COMPASSD_ETC "${etc}/compassd")
set(COMPASSD_DATA "${prefix}/share/compassd")
set(COMPASSD_DOC "${prefix}/share/doc/compassd")

set(unit_dir "$ENV{DESTDIR}${lib}/systemd/system")
message(STATUS "Installing: ${unit_dir}/compassd.service")
configure_file("${COMPASSD_DEPLOY_DIR}/systemd/compassd.service.in" "${unit_dir}/compassd.service" @ONLY)
# file(INSTALL) prepends $ENV{DESTDIR} itself; configure_file() and EXISTS do not.
file(INSTALL "${COMPASSD_DEPLOY_DIR}/udev/70-compassd.rules" DESTINATION "${lib}/udev/rules.d")

# The example configuration: never overwrite one the administrator has edited.
set(etc_dir "$ENV{DESTDIR}${COMPASSD_ETC}")
if(EXISTS "${etc_dir}/compassd.toml")
  message(STATUS "Keeping: ${etc_dir}/compassd.toml (exists; example at ${COMPASSD_DATA}/compassd.toml.example)")
else()
  message(STATUS "Installing: ${etc_dir}/compassd.toml")
  file(INSTALL "${COMPASSD_DEPLOY_DIR}/compassd.toml" DESTINATION "${COMPASSD_ETC}")
endif()
file(INSTALL "${COMPASSD_DEPLOY_DIR}/compassd.toml" DESTINATION "${COMPASSD_DATA}"
     RENAME compassd.toml.example)
