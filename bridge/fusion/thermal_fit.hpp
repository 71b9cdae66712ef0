// Temperature calibration of the IMU biases: from rest periods at several temperatures (the IMU's
// own temperature sensor), the accelerometer and gyroscope bias tempcos per axis, by weighted least
// squares linear in (T - reference), with quality figures and a pass/fail with reasons.
//
// Model per axis and sensor, over rests i held in orientation group o(i):
//   mean_i - known_i = c_o(i) + k * (T_i - T_ref) [+ q * (T_i - T_ref)^2, fitted only as a check]
// known_i is the specific force the caller knows the body felt at rest i (the chamber procedure's
// orientation: level, upside down, the six faces) for the accelerometer, zero for the gyroscope.
// Each orientation group gets its own intercept c_o: the scale and cross-axis terms (A·g) and the
// Earth rate differ between orientations but not with temperature, so they must not leak into the
// slope. k is the model's tempco (raw sensor frame, as CalibrationModel subtracts it). With a level
// and an upside-down group the common slope is the mean of the two, i.e. the bias tempco even when
// the z sensitivity has a tempco of its own (which a level-only run confuses with it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bridge/fusion/calibration_model.hpp"

namespace compass::fusion {

// One raw IMU sample with the IMU's temperature reading.
struct ThermalSample {
  std::uint64_t time_us{0};
  Vec3d acc_m_s2{0, 0, 0};    // raw (uncalibrated) SI
  Vec3d gyro_rad_s{0, 0, 0};  // raw (uncalibrated) SI
  double temperature_c{NAN};  // °C, the IMU's temperature sensor
};

// One soaked rest: the device still at one temperature in one orientation.
struct ThermalRest {
  Vec3d acc_mean_m_s2{0, 0, 0};
  Vec3d gyro_mean_rad_s{0, 0, 0};
  double temperature_c{0};          // °C, mean over the rest
  double temperature_range_c{0};    // °C, max - min over the rest (soak quality)
  double duration_s{0};
  std::size_t samples{0};
  // The specific force the body felt, body (accelerometer) frame, m/s² (+g up: level = {0, 0, g}).
  // Filled by the caller from its procedure, or by assign_face_gravity.
  Vec3d known_specific_force_m_s2{0, 0, 0};
  bool known{false};                // known_specific_force_m_s2 set
};

struct ThermalRestSettings {
  double max_temperature_range_c{0.3};  // °C, a rest is cut where the temperature leaves this band
  double min_duration_s{20};            // s, shorter soaked rests are dropped
  double guard_s{2};                    // s, dropped at both ends (filter transients, settling)
  double gravity_m_s2{9.80665};         // m/s², for the stillness test's |acc| check
};

// Still periods (imu_calibration's rest detection) cut where the temperature moves; NaN readings
// end a rest.
std::vector<ThermalRest> find_thermal_rests(const std::vector<ThermalSample>& samples,
                                            const ThermalRestSettings& s = {});

// For face procedures (level, upside down, six faces): the known specific force is the ±axis
// direction nearest the measured mean, times g. Biases and cross-axis terms are far below g, so
// the face is unambiguous; rests whose mean is more than max_tilt_deg off every face stay unknown.
void assign_face_gravity(std::vector<ThermalRest>& rests, double gravity_m_s2 = 9.80665, double max_tilt_deg = 5);

struct ThermalFitSettings {
  // °C: the temperature the model's other biases (gyro_bias_rad_s, acc_bias_m_s2) were measured at;
  // the fitted tempcos are taken about it. NaN: the rests' sample-weighted mean temperature.
  double reference_temperature_c{NAN};
  std::size_t min_rests{4};
  std::size_t min_temperature_levels{3};       // distinct temperatures (1 °C apart): linearity check
  double min_span_c{15};                       // °C, hottest - coldest rest
  double max_acc_residual_m_s2{0.005};         // m/s² RMS per axis (0.5 mg)
  double max_gyro_residual_rad_s{3.5e-4};      // rad/s RMS per axis (0.02 °/s)
  double max_acc_tempco_m_s2_per_c{0.05};      // m/s²/°C (~5 mg/°C): beyond this the data is suspect
  double max_gyro_tempco_rad_s_per_c{0.0175};  // rad/s/°C (1 °/s/°C)
  // The quadratic term is called warranted when it is significant (|q| / se(q) > this) AND its
  // largest effect over the span exceeds the floor below for that sensor.
  double quadratic_t_min{3};
  double quadratic_floor_acc_m_s2{0.001};      // m/s² (0.1 mg)
  double quadratic_floor_gyro_rad_s{1.75e-4};  // rad/s (0.01 °/s)
};

// The fit of one axis of one sensor.
struct ThermalAxisFit {
  double tempco_per_c{0};            // k, unit/°C
  double tempco_se_per_c{0};         // its standard error from the residual scatter, taking the rests as
                                     // independent: a bias that drifts in time (gyro random walk) while the
                                     // chamber steps up makes it optimistic
  double residual_rms{0};            // RMS of the rests' residuals after the linear fit
  double quadratic_per_c2{0};        // q of the check fit
  double quadratic_t{0};             // q / se(q) (0 when it cannot be estimated)
  double quadratic_effect{0};        // |q| * (largest |T - T_mid|)^2 over the span, unit
  bool quadratic_warranted{false};
};

struct ThermalFitQuality {
  std::size_t rests{0};              // rests used (known orientation, finite)
  std::size_t rests_ignored{0};      // rests without a known orientation
  std::size_t temperature_levels{0};
  std::size_t orientation_groups{0};
  double min_temperature_c{0}, max_temperature_c{0}, span_c{0};
  double acc_residual_m_s2{0};       // worst axis
  double gyro_residual_rad_s{0};     // worst axis
};

struct ThermalFitResult {
  bool pass{false};
  std::vector<std::string> reasons;   // why it fails (empty when pass)
  std::vector<std::string> warnings;  // kept model, but worth a look (e.g. a quadratic term)
  double reference_temperature_c{25};
  ThermalAxisFit acc[3], gyro[3];
  // Per orientation group: its known specific force and the accelerometer's intercept at the
  // reference temperature (mean - known: bias plus that orientation's scale/cross-axis share).
  std::vector<Vec3d> group_specific_force_m_s2, group_acc_offset_m_s2;
  Vec3d gyro_offset_rad_s{0, 0, 0};   // sample-weighted mean of the groups' gyro intercepts at T_ref
  ThermalFitQuality quality;
};

ThermalFitResult fit_thermal(const std::vector<ThermalRest>& rests, const ThermalFitSettings& s = {});

// The model with the fit's tempcos and reference temperature; every other field as it was except
// the id, derived from the previous id and the tempcos (a device then reports the new model).
CalibrationModel with_thermal_fit(const CalibrationModel& model, const ThermalFitResult& fit);

}  // namespace compass::fusion
