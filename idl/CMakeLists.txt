# DDS types: compass.idl (own topics, module compass::msg) and the ROS 2 twins under ros2/ in the
# folder layout and dds_ naming of rosidl, compiled by idlc into one C library, compass_idl.
# Generated headers: "compass.h", "sensor_msgs/msg/Imu.h", ...
idlc_generate(TARGET compass_idl_own FILES ${CMAKE_CURRENT_SOURCE_DIR}/compass.idl WARNINGS no-implicit-extensibility)

set(ros2_idl
  ros2/builtin_interfaces/msg/Time.idl
  ros2/std_msgs/msg/Header.idl
  ros2/geometry_msgs/msg/Vector3.idl
  ros2/geometry_msgs/msg/Quaternion.idl
  ros2/sensor_msgs/msg/Imu.idl
  ros2/sensor_msgs/msg/MagneticField.idl
  ros2/sensor_msgs/msg/FluidPressure.idl
  ros2/sensor_msgs/msg/Temperature.idl
  ros2/diagnostic_msgs/msg/KeyValue.idl
  ros2/diagnostic_msgs/msg/DiagnosticStatus.idl
  ros2/diagnostic_msgs/msg/DiagnosticArray.idl)
list(TRANSFORM ros2_idl PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
idlc_generate(TARGET compass_idl_ros2 FILES ${ros2_idl}
  BASE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ros2 INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/ros2
  FEATURES case-sensitive)  # ROS 2 names: Temperature_ with a member temperature_

# One real library so every user links the type descriptors once.
add_library(compass_idl STATIC)
target_link_libraries(compass_idl PUBLIC compass_idl_own compass_idl_ros2 CycloneDDS::ddsc)
set_target_properties(compass_idl PROPERTIES POSITION_INDEPENDENT_CODE ON LINKER_LANGUAGE C)

# libcompass-dev: what a DDS program needs to talk to compassd without this source tree.
#   include/compass/compass.h                the own types
#   include/compass/ros2/sensor_msgs/msg/... the ROS 2 twins (their headers include "std_msgs/msg/...",
#                                            so include/compass/ros2 is on the include path too)
#   LIBDIR/libcompass-idl.a                  the types' descriptors, position independent
#   LIBDIR/cmake/compass/                    find_package(compass CONFIG): compass::idl
#   LIBDIR/pkgconfig/compass-idl.pc          pkg-config --cflags --libs compass-idl
#   share/compass/idl/                       the IDL itself, for other languages' generators
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(compass_idl PROPERTIES OUTPUT_NAME compass-idl)
install(TARGETS compass_idl ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/compass.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/compass COMPONENT dev)
install(FILES compass.idl DESTINATION ${CMAKE_INSTALL_DATADIR}/compass/idl COMPONENT dev)
foreach(idl IN LISTS ros2_idl)
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR}/ros2 ${idl})
  get_filename_component(rel_dir ${rel} DIRECTORY)
  get_filename_component(stem ${rel} NAME_WE)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${rel_dir}/${stem}.h
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/compass/ros2/${rel_dir} COMPONENT dev)
  install(FILES ${idl} DESTINATION ${CMAKE_INSTALL_DATADIR}/compass/idl/ros2/${rel_dir} COMPONENT dev)
endforeach()

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/compass)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/compassConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/compassConfig.cmake INSTALL_DESTINATION ${config_dir}
  PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/compassConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/compassConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/compassConfigVersion.cmake
        DESTINATION ${config_dir} COMPONENT dev)

# The .pc file finds its prefix from where it lies, so a staged install works as well as /usr.
file(RELATIVE_PATH pc_to_prefix /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(${CMAKE_SOURCE_DIR}/cmake/compass-idl.pc.in ${CMAKE_CURRENT_BINARY_DIR}/compass-idl.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/compass-idl.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
