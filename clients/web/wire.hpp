// The messages compass-web sends a browser on its WebSocket (JSON text frames), built once per tick
// and shared by every browser. Numbers are written with the digits a display needs, NaN as null.
//
//   {"t":"hello","version":V,"commands":bool,"token":bool}          first, once
//   {"t":"tick","now":MS,"rows":[ROW...],"dev":[DEV...],"gone":[ID...]}   every tick
//     ROW = [device_id, HOST heading_magnetic_deg, heading_true_deg, roll_deg, pitch_deg,
//            heading_accuracy_deg, flags, DEVICE the same six, env temperature_c, pressure_pa,
//            altitude_m, sample age s]      (null where the device has not sent it)
//     DEV = {"id":ID,"status":{IDL members},"info":{...},"calibration":{...}}: only devices whose
//           state changed since the last tick (all of them in the first tick a browser gets)
//   {"t":"series","id":ID,"att":[[MS,source(0 DEVICE,1 HOST),heading_magnetic_deg,heading_true_deg,
//            roll_deg,pitch_deg,heading_accuracy_deg,flags]...],
//            "imu":[[MS,ax,ay,az(m/s²),gx,gy,gz(rad/s),temperature_c]...],
//            "mag":[[MS,measured x,y,z,calibrated x,y,z(µT)]...],
//            "env":[[MS,pressure_pa,temperature_c,altitude_m]...]}  the watched device's samples
//   {"t":"reply","request":N,"device":ID,"kind":K,"result":R,"message":TEXT}  a command's outcome
// MS: the sample's sample_time_ns (CLOCK_REALTIME) in milliseconds.
#pragma once

#include "clients/web/fleet.hpp"

#include <string>
#include <vector>

namespace compass::web {

std::string hello_message(bool commands, bool token_required);
// rows of every device, DEV objects of those listed in changed, and the gone ids.
std::string tick_message(const Fleet& fleet, const std::vector<std::string>& changed,
                         const std::vector<std::string>& gone, SteadyTime now);
std::string series_message(const std::string& device_id, const SeriesBuffer& series);

// Appends v with `digits` significant digits, or null when it is not finite.
void append_number(std::string& out, double v, int digits = 7);
void append_string(std::string& out, const std::string& s);

}  // namespace compass::web
