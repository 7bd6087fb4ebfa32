#pragma once
// The ROS messages the bridge uses, as C++20 can compile them. Debian's ROS 1 (roscpp 1.15, the
// generated sensor_msgs, std_msgs, geometry_msgs) names container types through
// Allocator::rebind<T>::other, which std::allocator lost in C++20, so the usual
// sensor_msgs::JointState (= JointState_<std::allocator<void>>) and roscpp's vector serializer do
// not compile here. The same message templates over RosAllocator, which keeps rebind, are the very
// same messages (members, MD5 sums, data types and wire format); only their C++ containers carry
// this allocator: strings are RosString, vectors std::vector<T, RosAllocator<T>>. Publish and
// subscribe with these aliases.

#include <memory>
#include <string>
#include <string_view>

#include <geometry_msgs/PoseArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>

namespace hudor::ros {

/// std::allocator<T> with the rebind member the generated messages and roscpp expect.
template <class T>
struct RosAllocator : std::allocator<T> {
  using value_type = T;
  RosAllocator() = default;
  template <class U>
  RosAllocator(const RosAllocator<U>&) noexcept {}  // NOLINT: rebinding converts
  template <class U>
  struct rebind {
    using other = RosAllocator<U>;
  };
};
template <class T, class U>
bool operator==(const RosAllocator<T>&, const RosAllocator<U>&) {
  return true;
}

using RosString = std::basic_string<char, std::char_traits<char>, RosAllocator<char>>;
[[nodiscard]] inline RosString to_ros_string(std::string_view s) { return RosString(s.data(), s.size()); }
[[nodiscard]] inline std::string to_std_string(const RosString& s) { return std::string(s.data(), s.size()); }

using JointStateMessage = sensor_msgs::JointState_<RosAllocator<void>>;
using ImageMessage = sensor_msgs::Image_<RosAllocator<void>>;
using CameraInfoMessage = sensor_msgs::CameraInfo_<RosAllocator<void>>;
using PoseArrayMessage = geometry_msgs::PoseArray_<RosAllocator<void>>;
using PoseStampedMessage = geometry_msgs::PoseStamped_<RosAllocator<void>>;
using StringMessage = std_msgs::String_<RosAllocator<void>>;

}  // namespace hudor::ros
