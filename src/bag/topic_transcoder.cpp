// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Converting whole topics between ROS 1 serialisation and ROS 2 CDR for the bag writers, by the
// message definition the input bag stores (transcode.hpp): the type name, the definition and
// the ROS 1 MD5 of the output topic, and each message's bytes.
#include "bag/internal.hpp"
#include "limo/bag/transcode.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace {

class DefinitionTranscoder final : public Transcoder {
 public:
  DefinitionTranscoder(StoredTopic out, MessageSchema schema)
      : out_(std::move(out)), schema_(std::move(schema)) {}
  const StoredTopic& output_topic() const override { return out_; }
  void Convert(const std::uint8_t* data,
               std::size_t size,
               std::vector<std::uint8_t>* out) const override {
    *out = out_.encoding == MessageEncoding::kCdr ? Ros1ToCdr(schema_, data, size)
                                                  : CdrToRos1(schema_, data, size);
  }

 private:
  StoredTopic out_;
  MessageSchema schema_;
};

}  // namespace

std::unique_ptr<Transcoder> MakeTranscoder(const StoredTopic& topic,
                                           MessageEncoding encoding,
                                           std::string* why) {
  if (topic.encoding == encoding) {
    *why = "already in that encoding";
    return nullptr;
  }
  if (topic.definition.empty()) {
    *why =
        "the bag stores no message definition for it (rosbag2 sqlite3 bags of ROS 2 Humble "
        "carry none), so it cannot be converted";
    return nullptr;
  }
  try {
    StoredTopic out = topic;
    out.encoding = encoding;
    out.messages = 0;
    if (encoding == MessageEncoding::kCdr) {
      MessageSchema schema = ParseMessageDefinition(topic.type, topic.definition, Dialect::kRos1);
      out.type = Ros2TypeName(topic.type);
      out.definition = Ros2DefinitionFromRos1(topic.type, topic.definition);
      out.md5sum.clear();
      out.callerid.clear();
      return std::make_unique<DefinitionTranscoder>(std::move(out), std::move(schema));
    }
    MessageSchema schema = ParseMessageDefinition(topic.type, topic.definition, Dialect::kRos2);
    out.type = Ros1TypeName(topic.type);
    out.definition = Ros1DefinitionFromRos2(topic.type, topic.definition);
    out.md5sum = Ros1Md5Sum(out.type, out.definition);
    out.latched = out.latched || topic.qos.find("transient_local") != std::string::npos;
    out.qos.clear();
    return std::make_unique<DefinitionTranscoder>(std::move(out), std::move(schema));
  } catch (const Error& e) {
    *why = e.what();
    return nullptr;
  }
}

}  // namespace limo::bag
