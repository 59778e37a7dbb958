// ROS 1 messages read by the definition their bag carries (the connection
// header's `message_definition`, the text `gendeps --cat` writes: the main
// type, then one "MSG: package/Type" section per nested type), without the
// generated C++ types of their package: NovAtel SPAN (`novatel_msgs/INSPVAX`,
// `BESTPOS`), u-blox (`ublox_msgs/NavPVT`) and the standard `NavSatFix`,
// `Odometry`, `PoseStamped` (docs/skygraph_import.md).
//
// The ROS 1 serialization walked here: little-endian primitives (bool, byte,
// char, int8..int64, uint8..uint64, float32, float64), `time` and `duration`
// as two 32-bit integers (sec, nsec), `string` as uint32 length + bytes,
// `T[]` as uint32 count + elements, `T[N]` as N elements, nested types in
// place. Constants (`type NAME=value`) take no bytes.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/status.h"

namespace skygraph::import {

// One scalar field of a decoded message.
struct FieldValue {
  enum class Kind { kNumber, kString, kTime };
  Kind kind = Kind::kNumber;
  double number = 0.0;          // kNumber (integers up to 2^53 exactly)
  int64_t sec = 0, nsec = 0;    // kTime: time or duration
  std::string text;             // kString
};

// The scalar fields of one message by dotted path ("header.stamp",
// "pose.pose.orientation.w"); fields inside arrays are walked, not kept.
class DecodedMessage {
 public:
  // Errors name the type and the missing or mistyped field.
  Result<double> Number(const std::string& path) const;
  Result<FieldValue> Time(const std::string& path) const;
  bool Has(const std::string& path) const { return values_.count(path) > 0; }

 private:
  friend class MessageSchema;
  std::string datatype_;
  std::map<std::string, FieldValue> values_;
};

class MessageSchema {
 public:
  // Parses a definition; errors name the datatype and the bad line or the
  // nested type that the text does not define.
  static Result<MessageSchema> Parse(const std::string& datatype, const std::string& definition);

  const std::string& datatype() const { return datatype_; }
  // True when the dotted path names a scalar (non-array) field.
  bool HasScalar(const std::string& path) const;
  // Ok when every path names a scalar field; else an error naming the type
  // and the first missing field.
  Status Require(const std::vector<std::string>& paths) const;
  // Walks one serialized message; a message shorter than its definition
  // needs, or longer, is an error naming the field where it ended.
  Result<DecodedMessage> Decode(const uint8_t* data, size_t size) const;

  struct Field {
    std::string type;   // primitive name, or a full "package/Type"
    std::string name;
    int array = -1;     // -1: scalar, 0: variable length T[], N: fixed T[N]
    bool primitive = true;
  };

 private:
  Status Walk(const std::string& type, const std::string& prefix, bool keep, const uint8_t* data, size_t size,
              size_t* pos, DecodedMessage* out) const;

  std::string datatype_;
  std::map<std::string, std::vector<Field>> types_;  // full type name -> fields
};

}  // namespace skygraph::import
