// Sensor error models with datasheet-based defaults. Source tags are those of SENSORS.md §5
// (V verified, D one source, U unverified / not published: then the value is a stated assumption).
// A device draws its own errors from these specs with its seed, so each simulated unit differs.
#pragma once

#include "sim/rng.hpp"
#include "sim/sim_math.hpp"

namespace compass::sim {

struct ImuErrorSpec {
  double gyro_noise_density_dps_rt_hz{0.015};   // 15 mdps/√Hz, QMI8658C datasheet (QC-DS) V
  double acc_noise_density_ug_rt_hz{150.0};     // 150 µg/√Hz, QMI8658C Rev A (QC-DS) V
  double gyro_bias_sigma_dps{0.3};              // U: QST publishes no ZRO figure (AT); assumption
  double gyro_bias_tempco_dps_per_c{0.05};      // ±0.05 dps/°C max (AT, D): drawn uniform in ±this
  double gyro_bias_walk_dps_rt_s{0.0005};       // U: no bias-stability figure published; assumption
  double gyro_scale_error_max{0.03};            // ±3 % board-level sensitivity tolerance (QC-DS) V
  double gyro_cross_axis_sigma{0.005};          // U: not published; 0.5 % assumption
  double acc_bias_sigma_mg{20.0};               // U: zero-g offset not published; assumption
  double acc_bias_tempco_mg_per_c{0.2};         // U: assumption
  double acc_scale_error_sigma{0.005};          // U: assumption
  double acc_cross_axis_sigma{0.005};           // U: assumption
};

struct MagErrorSpec {
  // RMS noise at OSR 512. The QMC5883L feature list gives 2 mG field resolution (QDS1, V); no noise
  // per OSR is published (U). Assumption: 2 mG = 0.2 µT RMS at OSR 512, growing with √(512/OSR).
  double noise_ut_osr512{0.2};
  double hard_iron_sigma_ut{8.0};               // board magnetism: assumption (the thesis's uncalibrated
                                                // heading errors of up to 12° need several µT)
  double soft_iron_sigma{0.03};                 // symmetric 3×3 perturbation of identity: assumption
  double cross_axis_sigma{0.002};               // ±0.2 %FS/G (datasheet 1.0 Table 2, remembered: U)
  double misalignment_sigma_deg{1.0};           // IMU-to-magnetometer mounting: assumption
  double temp_offset_c{30.0};                   // the temperature output's offset is not calibrated (T, LD)
};

struct BaroErrorSpec {
  // RMS noise per oversampling 1x..128x (DPS310 Table 16; 8x and 64x corroborated, rest U; 128x assumed).
  double noise_pa[8]{2.5, 1.0, 0.5, 0.4, 0.35, 0.3, 0.2, 0.2};
  double offset_sigma_pa{50.0};                 // absolute ±1 hPa (HP303B, V) taken as 2σ
  double tempco_pa_per_c{0.5};                  // 0.5 Pa/K (HP303B, V)
  double temp_offset_sigma_c{0.25};             // ±0.5 °C (HP303B, DPS310, V) taken as 2σ
  double temp_noise_c{0.01};                    // U: assumption
};

struct ErrorSpec {
  ImuErrorSpec imu{};
  MagErrorSpec mag{};
  BaroErrorSpec baro{};
  bool ideal{false};  // no errors and no noise at all (tests of exact scaling)
  // Which noise realisation the unit's chip models draw (0: the unit's own, as before). The drawn
  // errors depend on the seed alone, so a calibration run and a test run of the same unit can be
  // given independent noise.
  std::uint32_t noise_realisation{0};
};

// One unit's drawn errors. Apply functions take true body-frame values.
class DeviceErrors {
 public:
  void draw(const ErrorSpec& spec, Rng& rng);
  // Gyroscope: scale/cross-axis matrix, temperature-dependent bias plus random walk (advanced by dt).
  V3 gyro_rad_s(V3 true_rad_s, double temperature_c, double dt_s, Rng& rng);
  V3 acc_m_s2(V3 true_m_s2, double temperature_c) const;
  // Field in the magnetometer's own axes: misalignment, soft iron, cross-axis, then hard iron.
  V3 mag_ut(V3 true_body_ut) const;
  double pressure_pa(double true_pa, double temperature_c) const;
  double temperature_c(double true_c) const { return true_c + baro_temp_offset_c_; }
  const ErrorSpec& spec() const { return spec_; }
  V3 hard_iron_ut() const { return hard_iron_ut_; }
  const M3& soft_iron() const { return soft_iron_; }  // includes the cross-axis terms
  const M3& mag_misalignment() const { return mag_misalign_; }  // body vector → magnetometer axes
  V3 gyro_bias_rad_s(double temperature_c) const;
  const M3& gyro_matrix() const { return gyro_matrix_; }  // scale and cross-axis
  const M3& acc_matrix() const { return acc_matrix_; }  // scale and cross-axis
  V3 acc_bias_m_s2() const { return acc_bias_m_s2_; }   // at 25 °C

 private:
  ErrorSpec spec_{};
  M3 gyro_matrix_{}, acc_matrix_{}, soft_iron_{}, mag_misalign_{};
  V3 gyro_bias_rad_s_{}, gyro_tempco_rad_s_per_c_{}, gyro_walk_rad_s_{};
  V3 acc_bias_m_s2_{}, acc_tempco_m_s2_per_c_{};
  V3 hard_iron_ut_{};
  double baro_offset_pa_{0}, baro_temp_offset_c_{0};
};

}  // namespace compass::sim
