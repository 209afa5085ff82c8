// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Reading bags of any format through bag::MessageSource (storage.hpp): the topics and their
// types from the index or summary, the LiDAR and motor streams resolved from the rig or by type,
// and the bytes of each message handed to the decoders of messages.cpp. ROS 1 topics are
// recognised by their MD5 sums, ROS 2 topics by their type names (and definitions).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numeric>
#include <set>

#include "bag/internal.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/core/enum_names.hpp"
#include "limo/core/error.hpp"

namespace limo {
namespace {

constexpr std::pair<const char*, LidarMessageType> kLidarMessageTypeNames[] = {
    {"livox CustomMsg", LidarMessageType::kLivoxCustom},
    {"sensor_msgs/PointCloud2", LidarMessageType::kPointCloud2},
};
constexpr std::pair<const char*, MotorMessageType> kMotorMessageTypeNames[] = {
    {"std_msgs/String", MotorMessageType::kString},
    {"sensor_msgs/JointState", MotorMessageType::kJointState},
    {"std_msgs/Float64", MotorMessageType::kFloat64},
    {"std_msgs/Float32", MotorMessageType::kFloat32},
    {"stamped integer", MotorMessageType::kStampedInt},
};

}  // namespace

const char* ToString(LidarMessageType v) { return detail::NameOf(kLidarMessageTypeNames, v); }
const char* ToString(MotorMessageType v) { return detail::NameOf(kMotorMessageTypeNames, v); }

namespace bag {

std::optional<LidarMessageType> LidarTypeOf(const std::string& md5) {
  if (md5 == kLivoxCustomMsgMd5) return LidarMessageType::kLivoxCustom;
  if (md5 == kPointCloud2Type.ros1_md5) return LidarMessageType::kPointCloud2;
  return std::nullopt;
}

std::optional<MotorMessageType> MotorTypeOf(const std::string& md5, const std::string& definition) {
  if (md5 == kStringType.ros1_md5) return MotorMessageType::kString;
  if (md5 == kJointStateType.ros1_md5) return MotorMessageType::kJointState;
  if (md5 == kFloat64Type.ros1_md5) return MotorMessageType::kFloat64;
  if (md5 == kFloat32Type.ros1_md5) return MotorMessageType::kFloat32;
  if (ParseStampedIntDefinition(definition).valid) return MotorMessageType::kStampedInt;
  return std::nullopt;
}

std::optional<LidarMessageType> LidarTypeOf(const StoredTopic& t) {
  if (t.encoding == MessageEncoding::kRos1) return LidarTypeOf(t.md5sum);
  return LidarTypeOfRos2(t.type, t.definition);
}

std::optional<MotorMessageType> MotorTypeOf(const StoredTopic& t) {
  if (t.encoding == MessageEncoding::kRos1) return MotorTypeOf(t.md5sum, t.definition);
  return MotorTypeOfRos2(t.type, t.definition);
}

}  // namespace bag

namespace detail {

std::string Where(const std::string& path, const std::string& what) {
  return "bag " + path + ": " + what;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->source = bag::OpenMessageSource(path);
  const bag::MessageSource& source = *impl_->source;
  BagSummary& s = impl_->summary;
  s.path = path;
  s.format = source.format();
  s.file_bytes = source.file_bytes();
  s.warnings = source.warnings();
  bool any = false;
  std::int64_t first = 0, last = 0;
  for (std::size_t i = 0; i < source.topics().size(); ++i) {
    const bag::StoredTopic& st = source.topics()[i];
    impl_->index.emplace(st.name, i);
    BagTopic t;
    t.name = st.name;
    t.datatype = st.type;
    t.md5sum = st.md5sum;
    t.encoding = st.encoding;
    t.messages = st.messages;
    s.messages += st.messages;
    if (t.messages > 0) {
      t.first_s = bag::NsToSeconds(st.first_ns);
      t.last_s = bag::NsToSeconds(st.last_ns);
      first = any ? std::min(first, st.first_ns) : st.first_ns;
      last = any ? std::max(last, st.last_ns) : st.last_ns;
      any = true;
    }
    t.lidar = bag::LidarTypeOf(st);
    t.motor = bag::MotorTypeOf(st);
    s.topics.push_back(std::move(t));
  }
  if (any) {
    s.start_s = bag::NsToSeconds(first);
    s.end_s = bag::NsToSeconds(last);
  }
  std::sort(s.topics.begin(), s.topics.end(), [](const BagTopic& a, const BagTopic& b) {
    return a.name < b.name;
  });
}

const bag::StoredTopic& BagReader::Impl::Topic(const std::string& name, std::size_t* at) const {
  const auto it = index.find(name);
  if (it == index.end())
    throw Error(ErrorCode::kInvalidInput, detail::Where(summary.path, "no topic " + name));
  if (at) *at = it->second;
  return source->topics()[it->second];
}

BagReader::~BagReader() = default;

const BagSummary& BagReader::summary() const { return impl_->summary; }

const bag::MessageSource& BagReader::source() const { return *impl_->source; }

std::pair<double, double> BagReader::Window(double start_s, double duration_s) const {
  const double begin = impl_->summary.start_s + start_s;
  const double end = duration_s > 0.0 ? begin + duration_s : HUGE_VAL;
  return {start_s > 0.0 ? begin : -HUGE_VAL, end};
}

namespace {

std::string TopicList(const std::vector<const BagTopic*>& topics) {
  std::string s;
  for (const BagTopic* t : topics)
    s += (s.empty() ? "" : ", ") + t->name + " (" + t->datatype + ")";
  return s.empty() ? "none" : s;
}

/// The topic named `wanted`, or the only one `decodable` accepts.
const BagTopic& PickTopic(const BagSummary& s,
                          const std::string& wanted,
                          const char* role,
                          const char* option,
                          const char* types,
                          const std::function<bool(const BagTopic&)>& decodable) {
  std::vector<const BagTopic*> all, candidates;
  for (const BagTopic& t : s.topics) {
    all.push_back(&t);
    if (decodable(t)) candidates.push_back(&t);
  }
  if (!wanted.empty()) {
    for (const BagTopic& t : s.topics) {
      if (t.name != wanted) continue;
      if (!decodable(t)) {
        throw Error(ErrorCode::kInvalidInput,
                    "bag " + s.path + ": " + role + " topic " + wanted + " has type " + t.datatype +
                        ", which limo cannot read as a " + role + " stream (" + types + "); " +
                        role + " candidates: " + TopicList(candidates));
      }
      return t;
    }
    throw Error(ErrorCode::kInvalidInput,
                "bag " + s.path + ": no topic " + wanted + " (" + option + "); " + role +
                    " candidates: " + TopicList(candidates) + "; all topics: " + TopicList(all));
  }
  if (candidates.size() == 1) return *candidates.front();
  if (candidates.empty()) {
    throw Error(
        ErrorCode::kInvalidInput,
        "bag " + s.path + ": no " + role + " topic (" + types + ") among: " + TopicList(all));
  }
  throw Error(ErrorCode::kInvalidInput,
              "bag " + s.path + ": several " + role + " topics, choose one with " + option + ": " +
                  TopicList(candidates));
}

}  // namespace

BagStreams BagReader::Resolve(const LidarStream& lidar, const MotorStream& motor) const {
  const BagSummary& s = impl_->summary;
  BagStreams out;
  const BagTopic& l = PickTopic(s,
                                lidar.topic,
                                "LiDAR",
                                "--lidar-topic / lidar.topic",
                                "livox CustomMsg v1/v2, sensor_msgs/PointCloud2",
                                [](const BagTopic& t) { return t.lidar.has_value(); });
  out.lidar_topic = l.name;
  out.lidar_type = *l.lidar;
  out.lidar_datatype = l.datatype;
  const BagTopic& m =
      PickTopic(s,
                motor.topic,
                "motor",
                "--motor-topic / motor.topic",
                "std_msgs/String, sensor_msgs/JointState, std_msgs/Float64, std_msgs/Float32, a "
                "Header + integer message",
                [](const BagTopic& t) { return t.motor.has_value(); });
  out.motor_topic = m.name;
  out.motor_type = *m.motor;
  out.motor_datatype = m.datatype;
  const bool has_header = out.motor_type == MotorMessageType::kJointState ||
                          out.motor_type == MotorMessageType::kStampedInt;
  switch (motor.stamp) {
    case StampSource::kAuto:
      out.motor_stamp = has_header ? StampSource::kHeader : StampSource::kReceive;
      break;
    case StampSource::kHeader:
      if (!has_header) {
        throw Error(ErrorCode::kInvalidInput,
                    "motor.stamp is header, but " + m.name + " (" + m.datatype +
                        ") has no header: use stamp receive (or auto)");
      }
      out.motor_stamp = StampSource::kHeader;
      break;
    case StampSource::kReceive:
      out.motor_stamp = StampSource::kReceive;
      break;
  }
  return out;
}

namespace {

/// Calls `f(progress_fraction)` at most ~200 times over `total` steps.
class ProgressTicker {
 public:
  ProgressTicker(const ProgressCallback& cb, std::size_t total) : cb_(cb), total_(total) {
    step_ = std::max<std::size_t>(1, total / 200);
  }
  void Tick(std::size_t done) const {
    if (cb_ && total_ > 0 && done % step_ == 0)
      cb_(std::min(1.0, static_cast<double>(done) / static_cast<double>(total_)));
  }
  void Done() const {
    if (cb_) cb_(1.0);
  }

 private:
  const ProgressCallback& cb_;
  std::size_t total_;
  std::size_t step_;
};

}  // namespace

namespace {

/// Decodes the messages of the LiDAR stream, numbered from 1 in the order given (for errors).
class LidarDecoder {
 public:
  LidarDecoder(const std::string& path,
               const BagStreams& streams,
               const bag::StoredTopic& topic,
               const LidarStream& lidar)
      : path_(path), streams_(streams), topic_(topic), lidar_(lidar) {}

  void Decode(const bag::StoredMessage& m, LidarFrame* f) {
    ++index_;
    f->receive_s = bag::NsToSeconds(m.log_ns);
    try {
      if (streams_.lidar_type == LidarMessageType::kLivoxCustom) {
        bag::DecodeLivoxCustom(m.data, m.size, topic_.encoding, lidar_, &state_, f);
      } else {
        bag::DecodePointCloud2(m.data, m.size, topic_.encoding, lidar_, &state_, f);
      }
    } catch (const Error& e) {
      throw Error(e.code(),
                  detail::Where(path_,
                                streams_.lidar_topic + " message " + std::to_string(index_) +
                                    " at " + std::to_string(f->receive_s) + " s: " + e.what()));
    }
  }
  std::size_t decoded() const { return index_; }
  const TimeInterpretation& time() const { return state_.time; }

 private:
  const std::string& path_;
  const BagStreams& streams_;
  const bag::StoredTopic& topic_;
  const LidarStream& lidar_;
  bag::LidarDecodeState state_;
  std::size_t index_ = 0;
};

/// Decodes the messages of the motor stream, numbered from 1 in the order given (for errors).
class MotorDecoder {
 public:
  MotorDecoder(const std::string& path,
               const BagStreams& streams,
               const bag::StoredTopic& topic,
               const MotorStream& motor)
      : path_(path),
        streams_(streams),
        topic_(topic),
        motor_(motor),
        layout_(topic.encoding == bag::MessageEncoding::kRos1
                    ? bag::ParseStampedIntDefinition(topic.definition)
                    : bag::StampedIntLayoutOfRos2(topic.type, topic.definition)) {}

  MotorMessage Decode(const bag::StoredMessage& m) {
    ++index_;
    MotorMessage mm;
    mm.receive_s = bag::NsToSeconds(m.log_ns);
    try {
      bag::DecodeMotor(
          streams_.motor_type, layout_, m.data, m.size, topic_.encoding, motor_.joint, &mm);
    } catch (const Error& e) {
      throw Error(e.code(),
                  detail::Where(path_,
                                streams_.motor_topic + " message " + std::to_string(index_) +
                                    " at " + std::to_string(mm.receive_s) + " s: " + e.what()));
    }
    return mm;
  }

 private:
  const std::string& path_;
  const BagStreams& streams_;
  const bag::StoredTopic& topic_;
  const MotorStream& motor_;
  bag::StampedIntLayout layout_;
  std::size_t index_ = 0;
};

}  // namespace

void BagReader::ForEachLidarFrame(const BagStreams& streams,
                                  const LidarStream& lidar,
                                  double begin_s,
                                  double end_s,
                                  const std::function<bool(LidarFrame&)>& frame,
                                  TimeInterpretation* time,
                                  const ProgressCallback& progress) const {
  std::size_t topic = 0;
  LidarDecoder decoder(
      impl_->summary.path, streams, impl_->Topic(streams.lidar_topic, &topic), lidar);
  const std::int64_t begin = bag::SecondsToNs(begin_s), end = bag::SecondsToNs(end_s);
  LidarFrame f;
  const ProgressTicker ticker(progress, progress ? impl_->source->Count({topic}, begin, end) : 0);
  impl_->source->Read({topic}, begin, end, [&](const bag::StoredMessage& m) {
    decoder.Decode(m, &f);
    ticker.Tick(decoder.decoded());
    return frame(f);
  });
  ticker.Done();
  if (time) *time = decoder.time();
}

std::vector<MotorMessage> BagReader::ReadMotor(const BagStreams& streams,
                                               const MotorStream& motor,
                                               double begin_s,
                                               double end_s) const {
  std::size_t topic = 0;
  MotorDecoder decoder(
      impl_->summary.path, streams, impl_->Topic(streams.motor_topic, &topic), motor);
  const std::int64_t begin = bag::SecondsToNs(begin_s), end = bag::SecondsToNs(end_s);
  std::vector<MotorMessage> out;
  out.reserve(impl_->source->Count({topic}, begin, end));
  impl_->source->Read({topic}, begin, end, [&](const bag::StoredMessage& m) {
    out.push_back(decoder.Decode(m));
    return true;
  });
  return out;
}

std::vector<MotorMessage> BagReader::ReadWindow(const BagStreams& streams,
                                                const LidarStream& lidar,
                                                const MotorStream& motor,
                                                double begin_s,
                                                double end_s,
                                                double motor_margin_s,
                                                const std::function<bool(LidarFrame&)>& frame,
                                                TimeInterpretation* time,
                                                const ProgressCallback& progress) const {
  std::size_t lidar_topic = 0, motor_topic = 0;
  LidarDecoder lidar_decoder(
      impl_->summary.path, streams, impl_->Topic(streams.lidar_topic, &lidar_topic), lidar);
  MotorDecoder motor_decoder(
      impl_->summary.path, streams, impl_->Topic(streams.motor_topic, &motor_topic), motor);
  const std::int64_t begin = bag::SecondsToNs(begin_s), end = bag::SecondsToNs(end_s);
  // One pass over both topics from the margin before the window to the margin after it: every
  // chunk of a compressed bag is decompressed once. The motor messages are kept from the margin
  // before the window's start; once the LiDAR is done, the read goes on to the margin after the
  // last frame and the motor messages are trimmed to the margins around the frames read.
  const std::int64_t read_begin = bag::SecondsToNs(begin_s - motor_margin_s);
  const std::int64_t read_end = bag::SecondsToNs(end_s + motor_margin_s);
  std::vector<MotorMessage> motor_messages;
  std::vector<std::int64_t> motor_ns;
  LidarFrame f;
  bool lidar_done = false, any = false;
  std::int64_t first_ns = 0, last_ns = 0, stop_ns = read_end;
  const ProgressTicker ticker(progress,
                              progress ? impl_->source->Count({lidar_topic}, begin, end) : 0);
  impl_->source->Read(
      {lidar_topic, motor_topic}, read_begin, read_end, [&](const bag::StoredMessage& m) {
        if (lidar_done && m.log_ns > stop_ns) return false;
        if (m.topic == motor_topic) {
          motor_messages.push_back(motor_decoder.Decode(m));
          motor_ns.push_back(m.log_ns);
          return true;
        }
        if (lidar_done || m.log_ns < begin || m.log_ns > end) return true;
        lidar_decoder.Decode(m, &f);
        ticker.Tick(lidar_decoder.decoded());
        if (!any) first_ns = m.log_ns;
        any = true;
        last_ns = m.log_ns;
        if (!frame(f)) {
          lidar_done = true;
          stop_ns = bag::SecondsToNs(bag::NsToSeconds(last_ns) + motor_margin_s);
        }
        return true;
      });
  ticker.Done();
  if (time) *time = lidar_decoder.time();
  // The motor messages within the margins around the LiDAR messages read, as ReadMotor over
  // [first - margin, last + margin] would give them.
  std::vector<MotorMessage> out;
  if (!any) return out;
  const std::int64_t keep_begin = bag::SecondsToNs(bag::NsToSeconds(first_ns) - motor_margin_s);
  const std::int64_t keep_end = bag::SecondsToNs(bag::NsToSeconds(last_ns) + motor_margin_s);
  out.reserve(motor_messages.size());
  for (std::size_t i = 0; i < motor_messages.size(); ++i)
    if (motor_ns[i] >= keep_begin && motor_ns[i] <= keep_end) out.push_back(motor_messages[i]);
  return out;
}

// ---------------------------------------------------------------------------------------------

EncoderSamples ToEncoderSamples(const std::vector<MotorMessage>& messages,
                                StampSource stamp,
                                std::size_t* dropped_duplicates,
                                std::size_t* reordered) {
  std::vector<std::pair<double, double>> samples;
  samples.reserve(messages.size());
  std::size_t backwards = 0;
  for (const MotorMessage& m : messages) {
    const double t = stamp == StampSource::kHeader ? m.header_s : m.receive_s;
    if (!std::isfinite(t) || !std::isfinite(m.raw)) {
      throw Error(ErrorCode::kInvalidInput,
                  "motor message at bag time " + std::to_string(m.receive_s) +
                      " s has a non-finite stamp or value");
    }
    if (!samples.empty() && t < samples.back().first) ++backwards;
    samples.emplace_back(t, m.raw);
  }
  if (backwards) {
    std::stable_sort(samples.begin(), samples.end(), [](const auto& a, const auto& b) {
      return a.first < b.first;
    });
  }
  EncoderSamples out;
  out.times.reserve(samples.size());
  out.angles.reserve(samples.size());
  std::size_t duplicates = 0;
  for (const auto& [t, raw] : samples) {
    if (!out.times.empty() && t <= out.times.back()) {
      ++duplicates;
      continue;
    }
    out.times.push_back(t);
    out.angles.push_back(raw);
  }
  if (dropped_duplicates) *dropped_duplicates = duplicates;
  if (reordered) *reordered = backwards;
  return out;
}

BagData ReadBag(const std::string& path,
                const Rig& rig,
                const InputConfig& input,
                const ProgressCallback& progress) {
  const BagReader reader(path);
  const BagSummary& s = reader.summary();
  BagData data;
  BagReadInfo& info = data.info;
  info.streams = reader.Resolve(rig.lidar, rig.motor_stream);
  const auto [begin, end] = reader.Window(input.start_s, input.duration_s);
  if (begin > s.end_s) {
    throw Error(ErrorCode::kInvalidInput,
                detail::Where(path,
                              "--start " + std::to_string(input.start_s) +
                                  " s is beyond the bag's duration of " +
                                  std::to_string(s.duration_s()) + " s"));
  }
  Scan& scan = data.scan;
  const std::size_t cap = input.max_points;
  if (cap) {
    scan.points.reserve(cap);
    scan.times.reserve(cap);
    scan.intensity.reserve(cap);
  }
  // The motor samples around the LiDAR window (bag time; the stamps may lag or lead a little),
  // read in the same pass.
  constexpr double kMotorMargin = 2.0;
  bool first = true;
  const std::vector<MotorMessage> motor = reader.ReadWindow(
      info.streams,
      rig.lidar,
      rig.motor_stream,
      begin,
      end,
      kMotorMargin,
      [&](LidarFrame& f) {
        ++info.lidar_messages;
        if (first && cap == 0) {
          // No limit: size the buffers once from the first frame and the topic's message count
          // (growing 24-byte points by doubling costs copies and page faults on big bags).
          std::size_t messages = 0;
          for (const BagTopic& t : s.topics)
            if (t.name == info.streams.lidar_topic) messages = t.messages;
          const std::size_t guess = std::min<std::size_t>(messages * f.scan.size(), 200000000);
          scan.points.reserve(guess);
          scan.times.reserve(guess);
          scan.intensity.reserve(guess);
        }
        if (first) info.window_begin_s = f.receive_s;
        first = false;
        info.window_end_s = f.receive_s;
        info.dropped_zero += f.dropped_zero;
        info.dropped_nonfinite += f.dropped_nonfinite;
        const std::size_t take = cap ? std::min(f.scan.size(), cap - scan.size()) : f.scan.size();
        scan.points.insert(scan.points.end(), f.scan.points.begin(), f.scan.points.begin() + take);
        scan.times.insert(scan.times.end(), f.scan.times.begin(), f.scan.times.begin() + take);
        scan.intensity.insert(
            scan.intensity.end(), f.scan.intensity.begin(), f.scan.intensity.begin() + take);
        if (progress && cap)
          progress(0.95 * static_cast<double>(scan.size()) / static_cast<double>(cap));
        if (cap && scan.size() >= cap) {
          info.stopped_at_max_points = true;
          return false;
        }
        return true;
      },
      &info.time,
      cap ? ProgressCallback{} : progress);
  info.points = scan.size();
  if (scan.size() == 0) {
    throw Error(ErrorCode::kInvalidInput,
                detail::Where(path,
                              info.lidar_messages == 0
                                  ? "no " + info.streams.lidar_topic + " message in the window"
                                  : "the " + std::to_string(info.lidar_messages) + " " +
                                        info.streams.lidar_topic +
                                        " messages in the window hold no valid point (" +
                                        std::to_string(info.dropped_zero) + " no-return, " +
                                        std::to_string(info.dropped_nonfinite) + " non-finite)"));
  }
  info.motor_messages = motor.size();
  data.encoder = ToEncoderSamples(
      motor, info.streams.motor_stamp, &info.motor_duplicates, &info.motor_reordered);
  if (data.encoder.size() < 2) {
    throw Error(ErrorCode::kInvalidInput,
                detail::Where(path,
                              "the motor topic " + info.streams.motor_topic + " has " +
                                  std::to_string(data.encoder.size()) +
                                  " usable message(s) around the LiDAR window (bag time " +
                                  std::to_string(info.window_begin_s) + " to " +
                                  std::to_string(info.window_end_s) +
                                  " s); it must cover the LiDAR's time span"));
  }
  info.warnings = reader.summary().warnings;
  if (progress) progress(1.0);
  return data;
}

}  // namespace limo
