# compass_fusion: host fusion and calibration (C++20 + Eigen). Applies a calibration model to raw
# SI samples, runs the portable estimator in double and derives headings; fits calibrations.
add_library(compass_fusion STATIC
  alignment.cpp
  calibration_model.cpp
  calibration_procedure.cpp
  calibration_wire.cpp
  declination.cpp
  gyro_matrix_fit.cpp
  heading_accuracy.cpp
  host_fusion.cpp
  in_run_calibration.cpp
  imu_calibration.cpp
  mag_fit.cpp
  sphere_coverage.cpp
  thermal_fit.cpp)
target_include_directories(compass_fusion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(compass_fusion PUBLIC compass_core_headers compass_protocol compass_ahrs compass_thesis compass_wmm
                      Eigen3::Eigen)
set_target_properties(compass_fusion PROPERTIES POSITION_INDEPENDENT_CODE ON)
compass_warnings(compass_fusion)
