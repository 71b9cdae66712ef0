// The idlc-generated type descriptor of every C sample type this project publishes.
#pragma once

#include "compass.h"
#include "diagnostic_msgs/msg/DiagnosticArray.h"
#include "sensor_msgs/msg/FluidPressure.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/MagneticField.h"
#include "sensor_msgs/msg/Temperature.h"

namespace compass::dds {

template <class T>
struct TopicTraits;  // specialised below: static const dds_topic_descriptor_t* descriptor()

#define COMPASS_DDS_TOPIC_TRAITS(type)                                                   \
  template <>                                                                            \
  struct TopicTraits<type> {                                                             \
    static const dds_topic_descriptor_t* descriptor() { return &type##_desc; }          \
  };

COMPASS_DDS_TOPIC_TRAITS(compass_msg_Attitude)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_RawImu)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_RawMag)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_Environment)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_DeviceInfo)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_DeviceStatus)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_Calibration)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_CommandRequest)
COMPASS_DDS_TOPIC_TRAITS(compass_msg_CommandReply)
COMPASS_DDS_TOPIC_TRAITS(sensor_msgs_msg_dds__Imu_)
COMPASS_DDS_TOPIC_TRAITS(sensor_msgs_msg_dds__MagneticField_)
COMPASS_DDS_TOPIC_TRAITS(sensor_msgs_msg_dds__FluidPressure_)
COMPASS_DDS_TOPIC_TRAITS(sensor_msgs_msg_dds__Temperature_)
COMPASS_DDS_TOPIC_TRAITS(diagnostic_msgs_msg_dds__DiagnosticArray_)

#undef COMPASS_DDS_TOPIC_TRAITS

}  // namespace compass::dds
