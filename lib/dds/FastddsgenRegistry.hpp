#pragma once
// fastddsgen's own type support for every generated IDL type, by ROS type name: the reference the
// codec is checked against (tests) and the plain Fast DDS baseline (benchmark). Test/bench only;
// the bridge never links it.

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace omnindt::dds {

struct FastddsgenType {
  std::string ros_type;  // "px4_msgs/msg/VehicleOdometry"
  std::function<std::unique_ptr<eprosima::fastdds::dds::TopicDataType>()> make;
};
const std::vector<FastddsgenType> &fastddsgen_types();

}  // namespace omnindt::dds
