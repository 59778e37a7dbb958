#include "apps/import/bag_reader.h"

#include <algorithm>
#include <map>
#include <set>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "core/file_util.h"

namespace skygraph::import {

struct BagReader::Impl {
  struct OpenBag {
    std::string path;
    std::unique_ptr<rosbag::Bag> bag;
    ros::Time begin;
  };
  std::vector<OpenBag> bags;
};

BagReader::BagReader() : impl_(std::make_unique<Impl>()) {}
BagReader::~BagReader() = default;

Result<std::unique_ptr<BagReader>> BagReader::Open(const std::vector<std::string>& paths) {
  using R = Result<std::unique_ptr<BagReader>>;
  if (paths.empty()) return R::Error("no bag given");
  std::unique_ptr<BagReader> reader(new BagReader());
  std::map<std::string, size_t> topic_index;
  for (const std::string& path : paths) {
    if (!IsFile(path)) return R::Error(path + ": no such bag file");
    Impl::OpenBag ob;
    ob.path = path;
    ob.bag = std::make_unique<rosbag::Bag>();
    try {
      ob.bag->open(path, rosbag::bagmode::Read);
    } catch (const std::exception& e) {
      return R::Error(path + ": cannot read the bag (truncated, unindexed or not a ROS 1 bag): " + e.what());
    }
    try {
      rosbag::View all(*ob.bag);
      ob.begin = all.size() > 0 ? all.getBeginTime() : ros::TIME_MAX;
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        auto it = topic_index.find(c->topic);
        if (it == topic_index.end()) {
          it = topic_index.emplace(c->topic, reader->topics_.size()).first;
          reader->topics_.push_back(BagTopic{c->topic, c->datatype, c->md5sum, c->msg_def, 0});
        } else if (reader->topics_[it->second].datatype != c->datatype) {
          return R::Error(path + ": topic " + c->topic + " carries " + c->datatype + " here and " +
                          reader->topics_[it->second].datatype + " in another connection");
        }
      }
      for (BagTopic& t : reader->topics_) {
        rosbag::View v(*ob.bag, rosbag::TopicQuery(t.topic));
        t.messages += v.size();
      }
    } catch (const std::exception& e) {
      return R::Error(path + ": cannot read the bag's index: " + e.what());
    }
    reader->impl_->bags.push_back(std::move(ob));
  }
  std::stable_sort(reader->impl_->bags.begin(), reader->impl_->bags.end(),
                   [](const Impl::OpenBag& a, const Impl::OpenBag& b) { return a.begin < b.begin; });
  return reader;
}

const BagTopic* BagReader::Find(const std::string& topic) const {
  for (const BagTopic& t : topics_) {
    if (t.topic == topic) return &t;
  }
  return nullptr;
}

std::optional<int64_t> BagReader::FirstRecordSec() const {
  if (impl_->bags.empty() || impl_->bags.front().begin == ros::TIME_MAX) return std::nullopt;
  return static_cast<int64_t>(impl_->bags.front().begin.sec);
}

std::string BagReader::Names() const {
  std::string s;
  for (const Impl::OpenBag& b : impl_->bags) s += (s.empty() ? "" : ", ") + b.path;
  return s;
}

Status BagReader::Visit(const std::vector<std::string>& topics, const std::function<Status(const BagRecord&)>& visit) {
  std::map<std::string, size_t> counts;
  std::vector<uint8_t> bytes;
  for (const Impl::OpenBag& ob : impl_->bags) {
    std::string topic = "?";
    size_t index = 0;
    try {
      rosbag::View view(*ob.bag, rosbag::TopicQuery(topics));
      for (const rosbag::MessageInstance& m : view) {
        topic = m.getTopic();
        index = counts[topic]++;
        BagRecord r;
        r.bag = ob.path;
        r.topic = topic;
        r.datatype = m.getDataType();
        r.index = index;
        r.record_sec = m.getTime().sec;
        r.record_nsec = m.getTime().nsec;
        Status status;
        if (r.datatype == "sensor_msgs/PointCloud2") {
          const sensor_msgs::PointCloud2::ConstPtr pc = m.instantiate<sensor_msgs::PointCloud2>();
          if (pc == nullptr) {
            return Status::Error(ob.path + ": topic " + topic + ": message index " + std::to_string(index) +
                                 ": md5sum " + m.getMD5Sum() + " is not sensor_msgs/PointCloud2's " +
                                 ros::message_traits::MD5Sum<sensor_msgs::PointCloud2>::value());
          }
          CloudView cloud;
          cloud.height = pc->height;
          cloud.width = pc->width;
          cloud.is_bigendian = pc->is_bigendian != 0;
          cloud.point_step = pc->point_step;
          cloud.row_step = pc->row_step;
          cloud.data = pc->data.data();
          cloud.data_size = pc->data.size();
          for (const sensor_msgs::PointField& f : pc->fields) {
            cloud.fields.push_back(CloudField{f.name, f.offset, f.datatype, f.count});
          }
          r.cloud = &cloud;
          r.stamp_sec = pc->header.stamp.sec;
          r.stamp_nsec = pc->header.stamp.nsec;
          status = visit(r);
        } else {
          bytes.resize(m.size());
          ros::serialization::OStream stream(bytes.data(), static_cast<uint32_t>(bytes.size()));
          m.write(stream);
          r.bytes = &bytes;
          status = visit(r);
        }
        if (!status.ok()) return status;
      }
    } catch (const std::exception& e) {
      return Status::Error(ob.path + ": topic " + topic + ": message index " + std::to_string(index) +
                           ": cannot read (damaged bag?): " + e.what());
    }
  }
  return Status::Ok();
}

}  // namespace skygraph::import
