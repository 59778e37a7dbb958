// Reading ROS 1 bags (format 2.0) with Debian's rosbag_storage: no ROS
// master, no roscore, no catkin. sensor_msgs/PointCloud2 is deserialized
// with the generated sensor_msgs type (its md5sum checked); every other type
// is handed over serialized, with the definition its connection header
// carries (apps/import/ros_message.h). No ROS type appears in this header.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/import/point_cloud2.h"
#include "core/status.h"

namespace skygraph::import {

struct BagTopic {
  std::string topic;
  std::string datatype;    // "sensor_msgs/PointCloud2"
  std::string md5sum;
  std::string definition;  // the connection header's message_definition
  size_t messages = 0;     // over all bags
};

// One message, valid during the visit only.
struct BagRecord {
  std::string bag;          // the file it came from
  std::string topic;
  std::string datatype;
  size_t index = 0;         // 0-based index of the message on its topic, over the bags in time order
  int64_t record_sec = 0, record_nsec = 0;  // the time the recorder received it (ROS time, UTC)
  // sensor_msgs/PointCloud2 only:
  const CloudView* cloud = nullptr;
  int64_t stamp_sec = 0, stamp_nsec = 0;    // header.stamp (UTC)
  // every other type: the serialized message
  const std::vector<uint8_t>* bytes = nullptr;
};

class BagReader {
 public:
  // Opens every bag (a missing, truncated or unindexed file is an error
  // naming it); bags are visited in the order of their first message.
  static Result<std::unique_ptr<BagReader>> Open(const std::vector<std::string>& paths);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::vector<BagTopic>& topics() const { return topics_; }
  const BagTopic* Find(const std::string& topic) const;
  // The record time (POSIX seconds) of the first message of all bags; nullopt when they are empty.
  std::optional<int64_t> FirstRecordSec() const;
  // "bag1.bag, bag2.bag" for messages.
  std::string Names() const;

  // Visits the messages of the given topics, bag after bag, in time order
  // within a bag. A read failure (a damaged chunk, an md5sum that is not
  // sensor_msgs') names the bag, the topic and the message index; the
  // visitor's error stops the walk and is returned as it is.
  Status Visit(const std::vector<std::string>& topics, const std::function<Status(const BagRecord&)>& visit);

 private:
  BagReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<BagTopic> topics_;
};

}  // namespace skygraph::import
