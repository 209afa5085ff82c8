// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 1 bags (format 2.0) through Debian's rosbag_storage, with no ROS master: the index gives
// the topics, rosbag::View streams the messages in time order, and the bytes of each message
// are handed on as they are stored. The writer takes messages as bytes with their type, MD5 and
// definition given at run time (RawMessage) and keeps the connection header's callerid and
// latching.
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <set>

#include "bag/raw_message.hpp"
#include "bag/storage_internal.hpp"
#include "limo/core/error.hpp"

namespace limo::bag::detail {
namespace {

namespace fs = std::filesystem;

std::int64_t ToNs(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000 + static_cast<std::int64_t>(t.nsec);
}

/// A ROS time from nanoseconds, clamped to what ROS 1 can store ([TIME_MIN, TIME_MAX]).
ros::Time ToRosTime(std::int64_t ns) {
  if (ns <= 0) return ros::TIME_MIN;
  constexpr std::int64_t kMax = 4294967295LL * 1000000000 + 999999999;
  if (ns >= kMax) return ros::TIME_MAX;
  return ros::Time(static_cast<std::uint32_t>(ns / 1000000000),
                   static_cast<std::uint32_t>(ns % 1000000000));
}

/// Inside a catch block: rethrows limo::Error as is, anything from rosbag as kParse.
[[noreturn]] void Rethrow(const std::string& path) {
  try {
    throw;
  } catch (const Error&) {
    throw;
  } catch (const rosbag::BagUnindexedException&) {
    throw Error(ErrorCode::kParse,
                "bag " + path +
                    ": the bag is not indexed (its recording was interrupted); run `rosbag "
                    "reindex " +
                    path + "` and try again");
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kParse, "bag " + path + ": truncated or corrupt (" + e.what() + ")");
  }
}

class Ros1Source final : public MessageSource {
 public:
  explicit Ros1Source(const std::string& path) : path_(path) {
    std::error_code ec;
    bytes_ = fs::file_size(path, ec);
    try {
      bag_.open(path, rosbag::bagmode::Read);
      rosbag::View all(bag_);
      std::set<std::string> seen;
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        if (!seen.insert(c->topic).second) continue;
        StoredTopic t;
        t.name = c->topic;
        t.type = c->datatype;
        t.encoding = MessageEncoding::kRos1;
        t.md5sum = c->md5sum;
        t.definition = c->msg_def;
        if (c->header) {
          const auto latching = c->header->find("latching");
          t.latched = latching != c->header->end() && latching->second == "1";
          const auto callerid = c->header->find("callerid");
          if (callerid != c->header->end()) t.callerid = callerid->second;
        }
        rosbag::View one(bag_, rosbag::TopicQuery(c->topic));
        t.messages = one.size();
        if (t.messages > 0) {
          t.first_ns = ToNs(one.getBeginTime());
          t.last_ns = ToNs(one.getEndTime());
        }
        index_[t.name] = topics_.size();
        topics_.push_back(std::move(t));
      }
    } catch (...) {
      Rethrow(path);
    }
  }

  StorageFormat format() const override { return StorageFormat::kRos1; }
  const std::string& path() const override { return path_; }
  std::uint64_t file_bytes() const override { return bytes_; }
  const std::vector<StoredTopic>& topics() const override { return topics_; }
  std::vector<std::string> warnings() const override { return {}; }

  void Read(const std::vector<std::size_t>& topics,
            std::int64_t begin_ns,
            std::int64_t end_ns,
            const MessageCallback& f) const override {
    std::vector<std::uint8_t> buffer;
    try {
      rosbag::View view(bag_, Query(topics), ToRosTime(begin_ns), ToRosTime(end_ns));
      for (const rosbag::MessageInstance& m : view) {
        StoredMessage out;
        out.topic = index_.at(m.getTopic());
        out.log_ns = ToNs(m.getTime());
        out.publish_ns = out.log_ns;
        buffer.resize(m.size());
        ros::serialization::OStream stream(buffer.data(),
                                           static_cast<std::uint32_t>(buffer.size()));
        m.write(stream);
        out.data = buffer.data();
        out.size = buffer.size();
        if (!f(out)) break;
      }
    } catch (...) {
      Rethrow(path_);
    }
  }

  std::size_t Count(const std::vector<std::size_t>& topics,
                    std::int64_t begin_ns,
                    std::int64_t end_ns) const override {
    try {
      return rosbag::View(bag_, Query(topics), ToRosTime(begin_ns), ToRosTime(end_ns)).size();
    } catch (...) {
      Rethrow(path_);
    }
  }

 private:
  rosbag::TopicQuery Query(const std::vector<std::size_t>& topics) const {
    std::vector<std::string> names;
    if (topics.empty()) {
      for (const StoredTopic& t : topics_) names.push_back(t.name);
    } else {
      for (const std::size_t i : topics) names.push_back(topics_.at(i).name);
    }
    return rosbag::TopicQuery(names);
  }

  std::string path_;
  std::uint64_t bytes_ = 0;
  mutable rosbag::Bag bag_;
  std::vector<StoredTopic> topics_;
  std::map<std::string, std::size_t> index_;
};

/// A bag written to `<path>.partial` and renamed over `path` by Finish(); removed otherwise.
class Ros1Sink final : public MessageSink {
 public:
  Ros1Sink(const std::string& path, const SinkOptions& options)
      : path_(path), tmp_(path + ".partial") {
    const std::string& c = options.compression;
    // Checked before the file is created: a throwing constructor runs no destructor, which
    // would leave <path>.partial behind.
    if (!c.empty() && c != "none" && c != "lz4" && c != "bz2") {
      throw Error(ErrorCode::kInvalidConfig,
                  "ROS 1 bag compression must be none, lz4 or bz2, got '" + c + "'");
    }
    try {
      bag_.open(tmp_, rosbag::bagmode::Write);
      if (c == "lz4") {
        bag_.setCompression(rosbag::compression::LZ4);
      } else if (c == "bz2") {
        bag_.setCompression(rosbag::compression::BZ2);
      }
    } catch (const std::exception& e) {
      throw Error(ErrorCode::kIo, "cannot write bag " + path + ": " + e.what());
    }
  }
  ~Ros1Sink() override {
    if (finished_) return;
    try {
      bag_.close();
    } catch (...) {
    }
    std::error_code ec;
    fs::remove(tmp_, ec);
  }

  std::size_t AddTopic(const StoredTopic& topic) override {
    if (topic.encoding != MessageEncoding::kRos1) {
      throw Error(ErrorCode::kInvalidInput,
                  "bag " + path_ + ": topic " + topic.name + " (" + topic.type +
                      ") is CDR; a ROS 1 bag takes ROS 1 serialised messages");
    }
    if (topic.md5sum.empty()) {
      throw Error(ErrorCode::kInvalidInput,
                  "bag " + path_ + ": topic " + topic.name + " (" + topic.type +
                      ") has no MD5 sum; a ROS 1 bag needs one");
    }
    Topic t;
    t.name = topic.name;
    t.message.datatype = topic.type;
    t.message.md5sum = topic.md5sum;
    t.message.definition = topic.definition;
    auto header = boost::make_shared<ros::M_string>();
    (*header)["topic"] = topic.name;
    (*header)["type"] = topic.type;
    (*header)["md5sum"] = topic.md5sum;
    (*header)["message_definition"] = topic.definition;
    if (!topic.callerid.empty()) (*header)["callerid"] = topic.callerid;
    if (topic.latched) (*header)["latching"] = "1";
    t.header = header;
    topics_.push_back(std::move(t));
    return topics_.size() - 1;
  }

  void Write(std::size_t topic,
             std::int64_t log_ns,
             std::int64_t,
             const std::uint8_t* data,
             std::size_t size) override {
    Topic& t = topics_.at(topic);
    t.message.bytes.assign(data, data + size);
    try {
      bag_.write(t.name, ToRosTime(log_ns), t.message, t.header);
    } catch (const std::exception& e) {
      throw Error(ErrorCode::kIo, "cannot write bag " + path_ + ": " + e.what());
    }
  }

  void Finish() override {
    try {
      bag_.close();
    } catch (const std::exception& e) {
      throw Error(ErrorCode::kIo, "cannot write bag " + path_ + ": " + e.what());
    }
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) throw Error(ErrorCode::kIo, "cannot write bag " + path_ + ": " + ec.message());
    finished_ = true;
  }

 private:
  struct Topic {
    std::string name;
    limo::detail::RawMessage message;
    boost::shared_ptr<ros::M_string> header;
  };
  std::string path_, tmp_;
  rosbag::Bag bag_;
  std::vector<Topic> topics_;
  bool finished_ = false;
};

}  // namespace

std::unique_ptr<MessageSource> OpenRos1(const std::string& path) {
  return std::make_unique<Ros1Source>(path);
}

std::unique_ptr<MessageSink> CreateRos1(const std::string& path, const SinkOptions& options) {
  return std::make_unique<Ros1Sink>(path, options);
}

}  // namespace limo::bag::detail
