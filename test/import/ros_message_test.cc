#include "apps/import/ros_message.h"

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

namespace skygraph::import {
namespace {

// Little-endian serialization, as ROS 1 writes it.
class Writer {
 public:
  template <typename T>
  Writer& Put(T v) {
    const size_t n = bytes.size();
    bytes.resize(n + sizeof(T));
    std::memcpy(bytes.data() + n, &v, sizeof(T));
    return *this;
  }
  Writer& Str(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
    return *this;
  }
  std::vector<uint8_t> bytes;
};

// nav_msgs/Odometry as a bag's connection header carries it (gendeps --cat).
const char* kOdometry =
    "# This represents an estimate of a position and velocity in free space.\n"
    "Header header\n"
    "string child_frame_id\n"
    "geometry_msgs/PoseWithCovariance pose\n"
    "geometry_msgs/TwistWithCovariance twist\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "uint32 seq\ntime stamp\nstring frame_id\n"
    "================================================================================\n"
    "MSG: geometry_msgs/PoseWithCovariance\n"
    "Pose pose\nfloat64[36] covariance\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Pose\n"
    "Point position\nQuaternion orientation\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Point\n"
    "float64 x\nfloat64 y\nfloat64 z\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    "================================================================================\n"
    "MSG: geometry_msgs/TwistWithCovariance\n"
    "Twist twist\nfloat64[36] covariance\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Twist\n"
    "Vector3  linear\nVector3  angular\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\nfloat64 y\nfloat64 z\n";

std::vector<uint8_t> OdometryBytes() {
  Writer w;
  w.Put<uint32_t>(7).Put<uint32_t>(1556455456).Put<uint32_t>(250000000).Str("map").Str("base_link");
  for (double v : {1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 0.9}) w.Put<double>(v);  // position, orientation x y z w
  for (int i = 0; i < 36; ++i) w.Put<double>(i);
  for (int i = 0; i < 6; ++i) w.Put<double>(10 + i);
  for (int i = 0; i < 36; ++i) w.Put<double>(-i);
  return w.bytes;
}

TEST(MessageSchema, OdometryFieldsByPath) {
  auto schema = MessageSchema::Parse("nav_msgs/Odometry", kOdometry);
  ASSERT_TRUE(schema.ok()) << schema.message();
  EXPECT_TRUE(schema->HasScalar("pose.pose.orientation.w"));
  EXPECT_TRUE(schema->HasScalar("header.stamp"));
  EXPECT_FALSE(schema->HasScalar("pose.covariance"));  // an array
  EXPECT_FALSE(schema->HasScalar("pose.pose"));        // not a scalar
  EXPECT_FALSE(schema->HasScalar("pose.pose.orientation.q"));
  EXPECT_TRUE(schema->Require({"pose.pose.orientation.x", "twist.twist.angular.z"}).ok());
  const Status missing = schema->Require({"pose.pose.orientation.x", "latitude"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("nav_msgs/Odometry"), std::string::npos) << missing.message();
  EXPECT_NE(missing.message().find("'latitude'"), std::string::npos) << missing.message();

  const std::vector<uint8_t> bytes = OdometryBytes();
  auto m = schema->Decode(bytes.data(), bytes.size());
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_DOUBLE_EQ(m->Number("pose.pose.position.y").value(), 2.0);
  EXPECT_DOUBLE_EQ(m->Number("pose.pose.orientation.w").value(), 0.9);
  EXPECT_DOUBLE_EQ(m->Number("twist.twist.angular.z").value(), 15.0);
  EXPECT_DOUBLE_EQ(m->Number("header.seq").value(), 7.0);
  EXPECT_EQ(m->Time("header.stamp").value().sec, 1556455456);
  EXPECT_EQ(m->Time("header.stamp").value().nsec, 250000000);
  EXPECT_FALSE(m->Number("header.stamp").ok());  // a time, not a number
  EXPECT_FALSE(m->Number("nope").ok());
}

TEST(MessageSchema, ShortAndLongMessagesAreErrors) {
  auto schema = MessageSchema::Parse("nav_msgs/Odometry", kOdometry);
  ASSERT_TRUE(schema.ok());
  std::vector<uint8_t> bytes = OdometryBytes();
  auto cut = schema->Decode(bytes.data(), bytes.size() - 8);
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.message().find("ends inside field 'twist.covariance'"), std::string::npos) << cut.message();
  bytes.push_back(0);
  auto extra = schema->Decode(bytes.data(), bytes.size());
  ASSERT_FALSE(extra.ok());
  EXPECT_NE(extra.message().find("disagree"), std::string::npos) << extra.message();
  // A string whose length runs past the end.
  Writer w;
  w.Put<uint32_t>(0).Put<uint32_t>(0).Put<uint32_t>(0).Put<uint32_t>(1000000);
  auto s = schema->Decode(w.bytes.data(), w.bytes.size());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("header.frame_id"), std::string::npos) << s.message();
}

TEST(MessageSchema, PrimitivesArraysConstantsAndComments) {
  const char* def =
      "# a comment\n"
      "uint8 FLAG_OK=1   # a constant takes no bytes\n"
      "string NAME=a#b\n"
      "int8 a\nuint16 b\nint32 c\nuint64 d\nfloat32 e\nbool f\nchar g\nbyte h\nduration i\n"
      "uint8[4] fixed\nint16[] var\nstring[] names\n"
      "pkg/Inner[2] inner   # bare names resolve in the package\n"
      "Inner last\n"
      "==========\n"
      "MSG: pkg/Inner\n"
      "float64 v\n";
  auto schema = MessageSchema::Parse("pkg/Outer", def);
  ASSERT_TRUE(schema.ok()) << schema.message();
  Writer w;
  w.Put<int8_t>(-5).Put<uint16_t>(65000).Put<int32_t>(-123456).Put<uint64_t>(1ull << 40).Put<float>(1.5f);
  w.Put<uint8_t>(1).Put<uint8_t>('x').Put<int8_t>(-1).Put<int32_t>(-3).Put<int32_t>(5);
  for (int i = 0; i < 4; ++i) w.Put<uint8_t>(i);
  w.Put<uint32_t>(3).Put<int16_t>(1).Put<int16_t>(2).Put<int16_t>(3);
  w.Put<uint32_t>(2).Str("ab").Str("");
  w.Put<double>(7.0).Put<double>(8.0).Put<double>(9.5);
  auto m = schema->Decode(w.bytes.data(), w.bytes.size());
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m->Number("a").value(), -5);
  EXPECT_EQ(m->Number("b").value(), 65000);
  EXPECT_EQ(m->Number("c").value(), -123456);
  EXPECT_EQ(m->Number("d").value(), static_cast<double>(1ull << 40));
  EXPECT_EQ(m->Number("e").value(), 1.5);
  EXPECT_EQ(m->Number("f").value(), 1);
  EXPECT_EQ(m->Number("g").value(), 'x');
  EXPECT_EQ(m->Number("h").value(), -1);
  EXPECT_EQ(m->Time("i").value().sec, -3);
  EXPECT_EQ(m->Number("last.v").value(), 9.5);
  EXPECT_FALSE(m->Has("fixed"));
  EXPECT_FALSE(m->Has("inner.v"));  // inside an array: walked, not kept
  EXPECT_FALSE(m->Has("FLAG_OK"));
}

TEST(MessageSchema, BadDefinitionsNameTheProblem) {
  auto undefined = MessageSchema::Parse("novatel_msgs/INSPVAX", "novatel_msgs/CommonHeader header\nfloat64 latitude\n");
  ASSERT_FALSE(undefined.ok());
  EXPECT_NE(undefined.message().find("novatel_msgs/CommonHeader, which the message definition does not define"),
            std::string::npos)
      << undefined.message();
  auto bad_line = MessageSchema::Parse("a/B", "float64\n");
  ASSERT_FALSE(bad_line.ok());
  EXPECT_NE(bad_line.message().find("a/B definition line 1"), std::string::npos) << bad_line.message();
  auto bad_array = MessageSchema::Parse("a/B", "float64[x] v\n");
  EXPECT_FALSE(bad_array.ok());
  auto no_msg_line = MessageSchema::Parse("a/B", "a/C c\n=====================\nfloat64 v\n");
  ASSERT_FALSE(no_msg_line.ok());
  EXPECT_NE(no_msg_line.message().find("MSG:"), std::string::npos);
  EXPECT_FALSE(MessageSchema::Parse("NoPackage", "float64 v\n").ok());
  // A cyclic definition is refused while walking, not recursed forever.
  auto cyclic = MessageSchema::Parse("a/B", "a/B self\n");
  ASSERT_TRUE(cyclic.ok());
  const uint8_t none[1] = {0};
  auto walked = cyclic->Decode(none, 0);
  ASSERT_FALSE(walked.ok());
  EXPECT_NE(walked.message().find("cyclic"), std::string::npos) << walked.message();
}

}  // namespace
}  // namespace skygraph::import
