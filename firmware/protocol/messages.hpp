// The messages of the compassd wire protocol, one plain struct per message, with the widths they
// have on the wire. PROTOCOL.md is the normative spec (byte tables, units, versioning); this header
// mirrors it. Freestanding C++17: no heap, no exceptions, no RTTI.
#pragma once

#include <cstddef>
#include <cstdint>

#include "protocol/estimator_codes.hpp"

namespace compass::protocol {

inline constexpr std::uint8_t kProtoMajor = 1;  // a receiver rejects any other major version
inline constexpr std::uint8_t kProtoMinor = 1;  // minor versions only append fields or types
// 1.1: CALIBRATION / SET_CALIBRATION append the accelerometer misalignment, gyro matrix and bias tempcos.

inline constexpr std::size_t kHeaderSize = 10;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kMaxFrameSize = 254;  // header + payload + CRC, before COBS (one block)
inline constexpr std::size_t kMaxPayloadSize = kMaxFrameSize - kHeaderSize - kCrcSize;  // 240
inline constexpr std::size_t kMaxEncodedSize = kMaxFrameSize + 1;                       // COBS adds 1
inline constexpr std::size_t kMaxWireSize = kMaxEncodedSize + 2;  // plus a 0x00 before and after
inline constexpr std::size_t kWireOverhead = kHeaderSize + kCrcSize + 1 + 2;  // 17 bytes a frame

// Message types: 0x01..0x7F device -> host, 0x81..0xFF host -> device.
enum class MessageType : std::uint8_t {
  kDeviceInfo = 0x01,
  kRawImu = 0x02,
  kRawMag = 0x03,
  kEnvironment = 0x04,
  kAttitude = 0x05,
  kStatus = 0x06,
  kCalibration = 0x07,
  kAck = 0x08,
  kNack = 0x09,
  kTimeSyncReply = 0x0A,
  kText = 0x0B,

  kGetInfo = 0x81,
  kSetRates = 0x82,
  kSetEstimator = 0x83,
  kStartCalibration = 0x84,
  kSetCalibration = 0x85,
  kSaveParams = 0x86,
  kReboot = 0x87,
  kTimeSync = 0x88,
};

// Header flag bits; receivers ignore bits they do not know, senders set them to 0.
enum HeaderFlag : std::uint8_t {
  kHeaderFlagSeqRestart = 1u << 0,  // the sender (re)started its sequence counter here: no gap
  kHeaderFlagReply = 1u << 1,       // sent in answer to a command (ACK, NACK, TIME_SYNC_REPLY, ...)
};

struct Header {
  std::uint8_t proto_major{kProtoMajor};
  std::uint8_t proto_minor{kProtoMinor};
  MessageType type{MessageType::kText};
  std::uint8_t flags{0};
  std::uint16_t seq{0};       // one counter per direction, across all types, wraps at 2^16
  std::uint32_t t_dev_us{0};  // device µs since boot (mod 2^32) of the data-ready instant
};

// ---------------------------------------------------------------------------------------------
// Shared pieces

enum class ResetCause : std::uint8_t {
  kUnknown = 0,
  kPowerOn = 1,
  kPin = 2,
  kSoftware = 3,
  kIndependentWatchdog = 4,
  kWindowWatchdog = 5,
  kLowPower = 6,
  kBrownOut = 7,
};

// Stream rates; 0 switches a stream off. The device picks the nearest rate it supports and
// reports the rates in force in DEVICE_INFO.
struct Rates {
  std::uint16_t imu_rate_chz{0};          // RAW_IMU, centi-Hz (22420 = 224.2 Hz)
  std::uint16_t mag_rate_chz{0};          // RAW_MAG, centi-Hz
  std::uint16_t attitude_rate_chz{0};     // ATTITUDE, centi-Hz
  std::uint16_t environment_rate_chz{0};  // ENVIRONMENT, centi-Hz
  std::uint16_t status_rate_chz{0};       // STATUS, centi-Hz
  std::uint16_t info_period_ms{0};        // DEVICE_INFO period, ms
};

// The full calibration model, applied to SI values in this order:
//   mag_cal_ut = R(mag_to_imu) * S * (mag_ut - hard_iron_ut)
//   gyro_cal_rad_s = gyro_rad_s - gyro_bias_rad_s
//   acc_cal_m_s2[i] = acc_scale[i] * (acc_m_s2[i] - acc_bias_m_s2[i])
struct CalibrationModel {
  std::uint32_t calibration_id{0};   // 0 = identity / none
  float hard_iron_ut[3]{};           // µT, body (magnetometer) frame
  float soft_iron[9]{1, 0, 0, 0, 1, 0, 0, 0, 1};  // S, row-major, dimensionless
  float mag_to_imu_wxyz[4]{1, 0, 0, 0};           // unit quaternion, magnetometer frame -> IMU frame
  float gyro_bias_rad_s[3]{};        // rad/s
  float acc_bias_m_s2[3]{};          // m/s²
  float acc_scale[3]{1, 1, 1};       // dimensionless, per axis
  float fit_residual_ut{0};          // RMS residual of the magnetometer fit, µT (NaN = not fitted)
  float coverage{0};                 // fraction of the orientation sphere seen by the fit, 0..1
  // Since 1.1 (a 1.0 sender's payload ends above; these then keep their defaults):
  float acc_misalignment[9]{1, 0, 0, 0, 1, 0, 0, 0, 1};  // M_a, row-major, dimensionless, near identity
  float gyro_matrix[9]{1, 0, 0, 0, 1, 0, 0, 0, 1};       // M_g, row-major: scale, cross-axis, rotation
  float acc_bias_tempco_m_s2_per_c[3]{};      // m/s²/°C
  float gyro_bias_tempco_rad_s_per_c[3]{};    // rad/s/°C
  float reference_temperature_c{25};          // °C at which the biases above hold
};

// ---------------------------------------------------------------------------------------------
// Device -> host

struct DeviceInfo {
  std::uint8_t proto_major{kProtoMajor};  // the protocol version the firmware implements
  std::uint8_t proto_minor{kProtoMinor};
  std::uint8_t fw_major{0};
  std::uint8_t fw_minor{0};
  std::uint16_t fw_patch{0};
  std::uint32_t fw_build_id{0};  // e.g. the first 8 hex digits of the git commit
  std::uint8_t uid[12]{};        // STM32 96-bit unique ID, bytes as read from 0x1FFFF7E8 upwards
  std::uint32_t boot_counter{0};
  ResetCause reset_cause{ResetCause::kUnknown};
  std::uint8_t imu_chip_id{0};   // QMI8658C WHO_AM_I (0x05)
  std::uint8_t imu_revision{0};  // QMI8658C REVISION_ID (0x7C on Rev A)
  std::uint8_t mag_chip_id{0};   // QMC5883L reg 0x0D (0xFF)
  std::uint8_t baro_chip_id{0};  // HP5806 reg 0x0D (0x10)
  float acc_full_scale_m_s2{0};   // ± range
  float gyro_full_scale_rad_s{0}; // ± range
  float mag_full_scale_ut{0};     // ± range
  float acc_m_s2_per_count{0};
  float gyro_rad_s_per_count{0};
  float imu_temp_c_per_count{0};
  float mag_ut_per_count{0};
  float mag_temp_c_per_count{0};  // QMC5883L: gain only, offset uncalibrated (relative use)
  float pressure_pa_per_count{0};
  float baro_temp_c_per_count{0};
  Rates rates{};
  EstimatorId estimator_id{EstimatorId::kNone};
  std::uint32_t uart_baud{0};
  std::uint32_t calibration_id{0};  // the CalibrationModel in use
};

enum ImuSaturation : std::uint8_t {
  kSatAccX = 1u << 0, kSatAccY = 1u << 1, kSatAccZ = 1u << 2,
  kSatGyroX = 1u << 3, kSatGyroY = 1u << 4, kSatGyroZ = 1u << 5,
};

struct RawImu {
  std::int16_t acc_counts[3]{};   // x, y, z in the body frame; × acc_m_s2_per_count
  std::int16_t gyro_counts[3]{};  // × gyro_rad_s_per_count
  std::int16_t temp_counts{0};    // × imu_temp_c_per_count
  std::uint8_t saturation{0};     // ImuSaturation bits
};

enum MagStatus : std::uint8_t {
  kMagStatusDataReady = 1u << 0,  // QMC5883L STATUS1 DRDY
  kMagStatusOverflow = 1u << 1,   // STATUS1 OVL: an axis clipped, do not trust this sample
  kMagStatusDataSkipped = 1u << 2,  // STATUS1 DOR: a sample was missed before this one
};

struct RawMag {
  std::int16_t mag_counts[3]{};  // body frame; × mag_ut_per_count
  std::int16_t temp_counts{0};   // × mag_temp_c_per_count
  std::uint8_t status{0};        // MagStatus bits
};

enum EnvironmentValid : std::uint8_t {
  kEnvPressureValid = 1u << 0,
  kEnvTemperatureValid = 1u << 1,
};

struct Environment {
  std::int32_t pressure_counts{0};  // compensated, × pressure_pa_per_count
  std::int16_t temp_counts{0};      // compensated, × baro_temp_c_per_count
  std::uint8_t valid{0};            // EnvironmentValid bits
};

inline constexpr float kQuatCountsPerUnit = 16384.0f;  // Q14: 1.0 == 16384
inline constexpr float kHeadingAccuracyRadPerCount = 1e-4f;
inline constexpr std::uint16_t kHeadingAccuracyUnknown = 0xFFFF;

struct Attitude {
  std::int16_t q_counts[4]{16384, 0, 0, 0};  // w, x, y, z, Q14; body -> ENU
  EstimatorId estimator_id{EstimatorId::kNone};
  std::uint16_t flags{0};                    // EstimatorFlag bits
  std::uint16_t heading_accuracy_counts{kHeadingAccuracyUnknown};  // × 1e-4 rad, 1-sigma
};

enum SensorHealth : std::uint8_t {
  kHealthImuOk = 1u << 0,
  kHealthMagOk = 1u << 1,
  kHealthBaroOk = 1u << 2,
  kHealthImuStale = 1u << 3,   // no new IMU sample within two periods
  kHealthMagStale = 1u << 4,
  kHealthBaroStale = 1u << 5,
};

enum class CalibrationState : std::uint8_t {
  kNone = 0,        // identity model
  kLoaded = 1,      // loaded from flash
  kCollecting = 2,  // START_CALIBRATION running
  kFitted = 3,      // new model in use, not saved
  kFailed = 4,
  kReceived = 5,    // set by SET_CALIBRATION, not saved
};

// Self-test: two bits per sensor, 0 = not run, 1 = pass, 2 = fail.
enum class SelfTest : std::uint8_t { kNotRun = 0, kPass = 1, kFail = 2 };
inline constexpr unsigned kSelfTestAccShift = 0, kSelfTestGyroShift = 2, kSelfTestMagShift = 4,
                          kSelfTestBaroShift = 6;

struct Status {
  std::uint64_t uptime_us{0};         // unwrapped device time of t_dev_us
  std::uint16_t loop_load_permyriad{0};  // busy share of the main loop, 10000 = 100 %
  std::uint8_t sensor_health{0};      // SensorHealth bits
  std::uint16_t i2c_errors_imu{0};    // since boot, saturating
  std::uint16_t i2c_errors_mag{0};
  std::uint16_t i2c_errors_baro{0};
  std::uint32_t dropped_samples{0};   // sensor samples read too late or overwritten, since boot
  std::uint32_t tx_frames_dropped{0}; // frames not sent because the UART queue was full
  std::uint16_t rx_frames_rejected{0};  // host frames the device's decoder rejected, saturating
  CalibrationState calibration_state{CalibrationState::kNone};
  std::uint8_t self_test{0};          // SelfTest per sensor, see the shifts above
};

struct Calibration {
  CalibrationModel model{};
};

enum class ResultCode : std::uint8_t {
  kOk = 0,
  kUnknownCommand = 1,
  kBadArgument = 2,
  kBusy = 3,
  kNotSupported = 4,
  kStorageError = 5,
  kBadMagic = 6,
};

struct Ack {
  std::uint16_t command_seq{0};  // the seq of the command frame
  MessageType command_type{MessageType::kGetInfo};
  ResultCode result{ResultCode::kOk};
};

struct Nack {
  std::uint16_t command_seq{0};
  MessageType command_type{MessageType::kGetInfo};
  ResultCode result{ResultCode::kUnknownCommand};
};

struct TimeSyncReply {
  std::uint64_t host_time_us{0};  // echoed from TIME_SYNC
  std::uint64_t device_rx_us{0};  // device uptime when the TIME_SYNC frame's last byte arrived
  std::uint64_t device_tx_us{0};  // device uptime when this reply was queued
};

enum class TextSeverity : std::uint8_t { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

inline constexpr std::size_t kMaxTextSize = kMaxPayloadSize - 1;  // 239 bytes

struct Text {
  TextSeverity severity{TextSeverity::kInfo};
  std::uint8_t length{0};        // bytes used in text (not on the wire: implied by the frame size)
  char text[kMaxTextSize]{};     // UTF-8, not NUL-terminated
};

// ---------------------------------------------------------------------------------------------
// Host -> device

struct GetInfo {};

struct SetRates {
  Rates rates{};
};

struct SetEstimator {
  EstimatorId estimator_id{EstimatorId::kNone};
};

enum class CalibrationKind : std::uint8_t {
  kMagnetometer = 1,  // rotate through all orientations
  kGyroBias = 2,      // keep still
  kAccelerometer = 3, // six-position
};

struct StartCalibration {
  CalibrationKind kind{CalibrationKind::kMagnetometer};
  std::uint16_t duration_s{0};  // 0 = device default
};

struct SetCalibration {
  CalibrationModel model{};
};

inline constexpr std::uint32_t kSaveParamsMagic = 0x45564153u;  // "SAVE" little-endian
inline constexpr std::uint32_t kRebootMagic = 0x544F4F42u;      // "BOOT" little-endian

struct SaveParams {
  std::uint32_t magic{kSaveParamsMagic};  // anything else is NACKed with kBadMagic
};

enum class RebootMode : std::uint8_t { kNormal = 0, kBootloader = 1 };

struct Reboot {
  std::uint32_t magic{kRebootMagic};
  RebootMode mode{RebootMode::kNormal};
};

struct TimeSync {
  std::uint64_t host_time_us{0};  // host clock, echoed in TIME_SYNC_REPLY
};

// ---------------------------------------------------------------------------------------------
// Type traits: MessageTraits<T>::type and the payload size on the wire (TEXT: the minimum).
// minor0_payload_size: the size a 1.0 sender sends; shorter payloads of this exact size decode with
// the later fields at their defaults (PROTOCOL.md §5). Equal to payload_size where nothing was appended.

template <typename T>
struct MessageTraits;

#define COMPASS_PROTOCOL_MESSAGE_V(Struct, Type, Size, Minor0Size, Name) \
  template <>                                                             \
  struct MessageTraits<Struct> {                                          \
    static constexpr MessageType type = MessageType::Type;                \
    static constexpr std::size_t payload_size = Size;                     \
    static constexpr std::size_t minor0_payload_size = Minor0Size;        \
    static constexpr const char* name = Name;                             \
  };
#define COMPASS_PROTOCOL_MESSAGE(Struct, Type, Size, Name) COMPASS_PROTOCOL_MESSAGE_V(Struct, Type, Size, Size, Name)

COMPASS_PROTOCOL_MESSAGE(DeviceInfo, kDeviceInfo, 92, "DEVICE_INFO")
COMPASS_PROTOCOL_MESSAGE(RawImu, kRawImu, 15, "RAW_IMU")
COMPASS_PROTOCOL_MESSAGE(RawMag, kRawMag, 9, "RAW_MAG")
COMPASS_PROTOCOL_MESSAGE(Environment, kEnvironment, 7, "ENVIRONMENT")
COMPASS_PROTOCOL_MESSAGE(Attitude, kAttitude, 13, "ATTITUDE")
COMPASS_PROTOCOL_MESSAGE(Status, kStatus, 29, "STATUS")
COMPASS_PROTOCOL_MESSAGE_V(Calibration, kCalibration, 212, 112, "CALIBRATION")
COMPASS_PROTOCOL_MESSAGE(Ack, kAck, 4, "ACK")
COMPASS_PROTOCOL_MESSAGE(Nack, kNack, 4, "NACK")
COMPASS_PROTOCOL_MESSAGE(TimeSyncReply, kTimeSyncReply, 24, "TIME_SYNC_REPLY")
COMPASS_PROTOCOL_MESSAGE(Text, kText, 1, "TEXT")
COMPASS_PROTOCOL_MESSAGE(GetInfo, kGetInfo, 0, "GET_INFO")
COMPASS_PROTOCOL_MESSAGE(SetRates, kSetRates, 12, "SET_RATES")
COMPASS_PROTOCOL_MESSAGE(SetEstimator, kSetEstimator, 1, "SET_ESTIMATOR")
COMPASS_PROTOCOL_MESSAGE(StartCalibration, kStartCalibration, 3, "START_CALIBRATION")
COMPASS_PROTOCOL_MESSAGE_V(SetCalibration, kSetCalibration, 212, 112, "SET_CALIBRATION")
COMPASS_PROTOCOL_MESSAGE(SaveParams, kSaveParams, 4, "SAVE_PARAMS")
COMPASS_PROTOCOL_MESSAGE(Reboot, kReboot, 5, "REBOOT")
COMPASS_PROTOCOL_MESSAGE(TimeSync, kTimeSync, 8, "TIME_SYNC")

#undef COMPASS_PROTOCOL_MESSAGE
#undef COMPASS_PROTOCOL_MESSAGE_V

// The PROTOCOL.md name of a type ("RAW_IMU"), or nullptr for an unknown type.
const char* message_type_name(MessageType type);
// The fixed payload size of a known type (TEXT: its minimum, 1); false for an unknown type.
bool known_payload_size(MessageType type, std::size_t* size);
// The payload size a 1.0 sender sends for a known type (smaller than known_payload_size only for
// types that later minors extended); false for an unknown type.
bool minor0_payload_size(MessageType type, std::size_t* size);

// ---------------------------------------------------------------------------------------------
// A decoded message: the header and a tagged union of the payloads (header.type is the tag).

struct Message {
  Header header{};
  union Payload {
    // The payload structs have default member initialisers, so the union needs its own
    // constructor; it starts out as a default DEVICE_INFO.
    Payload() : device_info{} {}
    DeviceInfo device_info;
    RawImu raw_imu;
    RawMag raw_mag;
    Environment environment;
    Attitude attitude;
    Status status;
    Calibration calibration;
    Ack ack;
    Nack nack;
    TimeSyncReply time_sync_reply;
    Text text;
    GetInfo get_info;
    SetRates set_rates;
    SetEstimator set_estimator;
    StartCalibration start_calibration;
    SetCalibration set_calibration;
    SaveParams save_params;
    Reboot reboot;
    TimeSync time_sync;
  } payload;

  MessageType type() const { return header.type; }

  // The payload as T when the tag says so, else nullptr: `if (auto* imu = m.get<RawImu>())`.
  template <typename T>
  const T* get() const {
    return header.type == MessageTraits<T>::type ? member<T>(const_cast<Payload&>(payload)) : nullptr;
  }
  template <typename T>
  T* get() {
    return header.type == MessageTraits<T>::type ? member<T>(payload) : nullptr;
  }

  // Make this message a T (sets the tag and the payload; keeps seq, time and flags).
  template <typename T>
  T& set(const T& value) {
    header.type = MessageTraits<T>::type;
    T* p = member<T>(payload);
    *p = value;
    return *p;
  }

 private:
  template <typename T>
  static T* member(Payload& p);
};

template <> inline DeviceInfo* Message::member<DeviceInfo>(Payload& p) { return &p.device_info; }
template <> inline RawImu* Message::member<RawImu>(Payload& p) { return &p.raw_imu; }
template <> inline RawMag* Message::member<RawMag>(Payload& p) { return &p.raw_mag; }
template <> inline Environment* Message::member<Environment>(Payload& p) { return &p.environment; }
template <> inline Attitude* Message::member<Attitude>(Payload& p) { return &p.attitude; }
template <> inline Status* Message::member<Status>(Payload& p) { return &p.status; }
template <> inline Calibration* Message::member<Calibration>(Payload& p) { return &p.calibration; }
template <> inline Ack* Message::member<Ack>(Payload& p) { return &p.ack; }
template <> inline Nack* Message::member<Nack>(Payload& p) { return &p.nack; }
template <> inline TimeSyncReply* Message::member<TimeSyncReply>(Payload& p) { return &p.time_sync_reply; }
template <> inline Text* Message::member<Text>(Payload& p) { return &p.text; }
template <> inline GetInfo* Message::member<GetInfo>(Payload& p) { return &p.get_info; }
template <> inline SetRates* Message::member<SetRates>(Payload& p) { return &p.set_rates; }
template <> inline SetEstimator* Message::member<SetEstimator>(Payload& p) { return &p.set_estimator; }
template <> inline StartCalibration* Message::member<StartCalibration>(Payload& p) { return &p.start_calibration; }
template <> inline SetCalibration* Message::member<SetCalibration>(Payload& p) { return &p.set_calibration; }
template <> inline SaveParams* Message::member<SaveParams>(Payload& p) { return &p.save_params; }
template <> inline Reboot* Message::member<Reboot>(Payload& p) { return &p.reboot; }
template <> inline TimeSync* Message::member<TimeSync>(Payload& p) { return &p.time_sync; }

// Construct a message of type T with the given payload (header defaults: current version, seq 0).
template <typename T>
Message make_message(const T& payload, std::uint32_t t_dev_us = 0, std::uint8_t flags = 0) {
  Message m{};
  m.header.t_dev_us = t_dev_us;
  m.header.flags = flags;
  m.set(payload);
  return m;
}

}  // namespace compass::protocol
