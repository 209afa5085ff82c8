// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 2's conventions on DDS, proved across two DDS implementations (no ROS 2 here): a Fast DDS
// participant (ROS 2's default RMW; types from fastddsgen) and a Cyclone DDS one (limo's; types
// from idlc), both from the same IDL, exchange ROS 2 messages on one host, and what each
// announces is read from the other's discovery.

#include <dds/dds.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fastdds/livox_ros_driver2PubSubTypes.h"
#include "fastdds/sensor_msgsPubSubTypes.h"
#include "fastdds/std_msgsPubSubTypes.h"
#include "fastdds/tf2_msgsPubSubTypes.h"
#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/error.hpp"
#include "limo/ros2/conventions.hpp"
#include "limo/ros2/dds.hpp"
#include "livox_ros_driver2.h"
#include "sensor_msgs.h"
#include "std_msgs.h"
#include "tf2_msgs.h"

namespace limo::ros2 {
namespace {

namespace fdds = eprosima::fastdds::dds;

TEST(Ros2Names, TopicsAndTypesMapAsRos2MapsThem) {
  EXPECT_EQ(DdsTopicName("/livox/lidar"), "rt/livox/lidar");
  EXPECT_EQ(DdsTopicName("tf_static"), "rt/tf_static");
  EXPECT_EQ(DdsTopicName("points", "/robot1"), "rt/robot1/points");
  EXPECT_EQ(FullyQualifiedName("points", "/robot1/limo"), "/robot1/limo/points");
  EXPECT_EQ(DdsTypeName("sensor_msgs/msg/PointCloud2"), "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_EQ(DdsTypeName("livox_ros_driver2/msg/CustomMsg"),
            "livox_ros_driver2::msg::dds_::CustomMsg_");
  for (const char* bad : {"", "/a//b", "/a/", "/1lidar", "/a b", "~/x", "/a-b"}) {
    try {
      DdsTopicName(bad);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig) << bad;
      EXPECT_NE(std::string(e.what()).find("ROS 2 topic name"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(RosTopicName("rt/livox/lidar"), "/livox/lidar");
  EXPECT_EQ(RosTopicName("rq/limo/recalibrateRequest"), "");
  EXPECT_EQ(RosTopicName("DCPSParticipant"), "");
  EXPECT_EQ(RosTypeName("sensor_msgs::msg::dds_::PointCloud2_"), "sensor_msgs/msg/PointCloud2");
  EXPECT_EQ(RosTypeName(DdsTypeName("tf2_msgs/msg/TFMessage")), "tf2_msgs/msg/TFMessage");
  EXPECT_EQ(RosTypeName("MyType"), "");
  EXPECT_THROW(DdsTypeName("sensor_msgs/PointCloud2"), Error);
  EXPECT_THROW(DdsTypeName("sensor_msgs/srv/X"), Error);
  EXPECT_THROW(DdsTypeName("/msg/X"), Error);
}

TEST(Ros2Names, QosProfilesAndDomainAreRmws) {
  EXPECT_EQ(DefaultQos().reliability, QosProfile::Reliability::kReliable);
  EXPECT_EQ(DefaultQos().durability, QosProfile::Durability::kVolatile);
  EXPECT_EQ(DefaultQos().depth, 10);
  EXPECT_EQ(SensorDataQos().reliability, QosProfile::Reliability::kBestEffort);
  EXPECT_EQ(SensorDataQos().depth, 5);
  EXPECT_EQ(LatchedQos().durability, QosProfile::Durability::kTransientLocal);
  EXPECT_EQ(LatchedQos().depth, 1);
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(DomainIdFromEnvironment(), 0);
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(DomainIdFromEnvironment(), 42);
  for (const char* bad : {"-1", "233", "4x", "x"}) {
    setenv("ROS_DOMAIN_ID", bad, 1);
    EXPECT_THROW(DomainIdFromEnvironment(), Error) << bad;
  }
  unsetenv("ROS_DOMAIN_ID");
}

// A domain of this process's own (tests run in parallel processes), and a topic of its own.
int TestDomain() { return 100 + static_cast<int>(getpid() % 100); }
std::string TestTopic(const std::string& base) {
  return base + "_" + std::to_string(static_cast<long>(getpid()));
}

// What a Fast DDS participant discovers of the other participants' writers.
class Discovery : public fdds::DomainParticipantListener {
 public:
  struct Writer {
    std::string topic, type;
    bool reliable;
  };
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(mutex_);
    writers_.push_back({info.info.topicName().to_string(),
                        info.info.typeName().to_string(),
                        info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS});
  }
  std::vector<Writer> writers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return writers_;
  }

 private:
  std::mutex mutex_;
  std::vector<Writer> writers_;
};

// A Fast DDS participant with one type registered, deleted with everything in it.
class FastPeer {
 public:
  FastPeer(int domain, fdds::TopicDataType* type, fdds::DomainParticipantListener* listener)
      : type_(type) {
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        domain, fdds::PARTICIPANT_QOS_DEFAULT, listener);
    type_.register_type(participant_);
  }
  ~FastPeer() {
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  fdds::Topic* Topic(const std::string& name) {
    return participant_->create_topic(name, type_.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  std::string type_name() const { return type_.get_type_name(); }
  fdds::DomainParticipant* participant() { return participant_; }

 private:
  fdds::TypeSupport type_;
  fdds::DomainParticipant* participant_ = nullptr;
};

// A Fast DDS writer with rmw_fastrtps' default QoS (reliable, keep last 10).
fdds::DataWriter* DefaultWriter(FastPeer* peer, const std::string& topic) {
  fdds::Publisher* pub = peer->participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 10;
  return pub->create_datawriter(peer->Topic(topic), wq);
}

// The Livox driver's message: 2000 points 5 us apart.
livox_ros_driver2::msg::dds_::CustomMsg_ LivoxMessage() {
  livox_ros_driver2::msg::dds_::CustomMsg_ msg;
  msg.header().frame_id("livox_frame");
  msg.header().stamp().sec(1700000000);
  msg.header().stamp().nanosec(123456789);
  msg.timebase(1700000000123456789ull);
  msg.lidar_id(3);
  for (std::uint32_t i = 0; i < 2000; ++i) {
    livox_ros_driver2::msg::dds_::CustomPoint_ p;
    p.offset_time(i * 5000u);
    p.x(0.5f * static_cast<float>(i) + 1.0f);
    p.y(-1.0f);
    p.z(0.25f);
    p.reflectivity(static_cast<std::uint8_t>(i % 256));
    p.tag(0x10);
    p.line(static_cast<std::uint8_t>(i % 4));
    msg.points().push_back(p);
  }
  msg.point_num(static_cast<std::uint32_t>(msg.points().size()));
  return msg;
}

// A Cyclone DDS participant with one reader (the node's side), deleted with it.
struct CycloneReader {
  CycloneReader(const dds_topic_descriptor_t* type, const std::string& topic, const QosProfile& q)
      : participant(dds_create_participant(TestDomain(), nullptr, nullptr)) {
    const dds_entity_t t = dds_create_topic(participant, type, topic.c_str(), nullptr, nullptr);
    const CycloneQos qos(q);
    reader = dds_create_reader(participant, t, qos.get(), nullptr);
  }
  ~CycloneReader() { dds_delete(participant); }
  dds_entity_t participant, reader = 0;
};

TEST(Ros2Interop, FastDdsCustomMsgReachesCycloneDds) {
  const std::string topic = DdsTopicName(TestTopic("/livox/lidar"));
  EXPECT_STREQ(livox_ros_driver2_msg_dds__CustomMsg__desc.m_typename,
               DdsTypeName("livox_ros_driver2/msg/CustomMsg").c_str());
  const CycloneReader node(&livox_ros_driver2_msg_dds__CustomMsg__desc, topic, DefaultQos());
  ASSERT_GT(node.reader, 0);
  const dds_entity_t reader = node.reader;
  // Fast DDS: a ROS 2 driver's side.
  FastPeer peer(TestDomain(), new livox_ros_driver2::msg::dds_::CustomMsg_PubSubType(), nullptr);
  EXPECT_EQ(peer.type_name(), DdsTypeName("livox_ros_driver2/msg/CustomMsg"));
  fdds::DataWriter* writer = DefaultWriter(&peer, topic);
  ASSERT_NE(writer, nullptr);
  livox_ros_driver2::msg::dds_::CustomMsg_ msg = LivoxMessage();

  bool got = false;
  for (int attempt = 0; attempt < 100 && !got; ++attempt) {
    writer->write(&msg);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    void* samples[1] = {nullptr};
    dds_sample_info_t info[1];
    const int n = dds_take(reader, samples, info, 1, 1);
    if (n > 0 && info[0].valid_data) {
      const auto* m = static_cast<const livox_ros_driver2_msg_dds__CustomMsg_*>(samples[0]);
      EXPECT_STREQ(m->header.frame_id, "livox_frame");
      EXPECT_EQ(m->header.stamp.sec, 1700000000);
      EXPECT_EQ(m->header.stamp.nanosec, 123456789u);
      EXPECT_EQ(m->timebase, 1700000000123456789ull);
      EXPECT_EQ(m->lidar_id, 3);
      ASSERT_EQ(m->points._length, 2000u);
      EXPECT_EQ(m->point_num, 2000u);
      for (std::uint32_t i = 0; i < m->points._length; ++i) {
        const auto& p = m->points._buffer[i];
        EXPECT_EQ(p.offset_time, i * 5000u);
        EXPECT_EQ(p.x, 0.5f * static_cast<float>(i) + 1.0f);
        EXPECT_EQ(p.reflectivity, i % 256);
        EXPECT_EQ(p.line, i % 4);
      }
      got = true;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  EXPECT_TRUE(got) << "no CustomMsg from Fast DDS on " << topic << " within 5 s";
}

// The node's input path: a live sample's serialized CDR through the bag layer's decoders, as a
// recorded ROS 2 message.
TEST(Ros2Interop, LiveSamplesDecodeWithTheBagLayersDecoders) {
  const std::string lidar_topic = DdsTopicName(TestTopic("/livox/lidar_cdr"));
  const std::string motor_topic = DdsTopicName(TestTopic("/rotorpos"));
  const CycloneReader lidar(
      &livox_ros_driver2_msg_dds__CustomMsg__desc, lidar_topic, SensorDataQos());
  const CycloneReader motor(&std_msgs_msg_dds__String__desc, motor_topic, DefaultQos());
  FastPeer lidar_peer(
      TestDomain(), new livox_ros_driver2::msg::dds_::CustomMsg_PubSubType(), nullptr);
  FastPeer motor_peer(TestDomain(), new std_msgs::msg::dds_::String_PubSubType(), nullptr);
  fdds::DataWriter* lw = DefaultWriter(&lidar_peer, lidar_topic);
  fdds::DataWriter* mw = DefaultWriter(&motor_peer, motor_topic);
  ASSERT_NE(lw, nullptr);
  ASSERT_NE(mw, nullptr);
  livox_ros_driver2::msg::dds_::CustomMsg_ msg = LivoxMessage();
  std_msgs::msg::dds_::String_ angle;
  angle.data("123.25");
  std::vector<SerializedSample> frames, angles;
  for (int attempt = 0; attempt < 100 && (frames.empty() || angles.empty()); ++attempt) {
    lw->write(&msg);
    mw->write(&angle);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (SerializedSample& s : TakeSerialized(lidar.reader)) frames.push_back(std::move(s));
    for (SerializedSample& s : TakeSerialized(motor.reader)) angles.push_back(std::move(s));
  }
  ASSERT_FALSE(frames.empty()) << "no CustomMsg on " << lidar_topic;
  ASSERT_FALSE(angles.empty()) << "no String on " << motor_topic;
  // CDR with the encapsulation header (little endian, plain CDR), as in a ROS 2 bag.
  ASSERT_GE(frames[0].cdr.size(), 4u);
  EXPECT_EQ(frames[0].cdr[0], 0x00);
  EXPECT_EQ(frames[0].cdr[1], 0x01);
  LidarStream stream;
  bag::LidarDecodeState state;
  LidarFrame frame;
  bag::DecodeLivoxCustom(frames[0].cdr.data(),
                         frames[0].cdr.size(),
                         bag::MessageEncoding::kCdr,
                         stream,
                         &state,
                         &frame);
  ASSERT_EQ(frame.scan.size(), 2000u);
  EXPECT_EQ(frame.stamp_s, 1700000000.123456789);
  for (std::size_t i = 0; i < frame.scan.size(); ++i) {
    EXPECT_EQ(frame.scan.points[i].x(), 0.5f * static_cast<float>(i) + 1.0f);
    EXPECT_NEAR(frame.scan.times[i], 1700000000.123456789 + 5e-6 * static_cast<double>(i), 1e-6);
    EXPECT_EQ(frame.ring[i], i % 4);
  }
  MotorMessage m;
  bag::DecodeMotor(MotorMessageType::kString,
                   bag::StampedIntLayout{},
                   angles[0].cdr.data(),
                   angles[0].cdr.size(),
                   bag::MessageEncoding::kCdr,
                   "",
                   &m);
  EXPECT_EQ(m.raw, 123.25);
}

TEST(Ros2Interop, CycloneDdsPointCloud2IsSeenByFastDdsWithRos2NamesAndQos) {
  const std::string ros_topic = TestTopic("/limo/points");
  const std::string topic = DdsTopicName(ros_topic);
  Discovery discovery;
  FastPeer peer(TestDomain(), new sensor_msgs::msg::dds_::PointCloud2_PubSubType(), &discovery);
  fdds::Subscriber* sub = peer.participant()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  fdds::DataReader* reader = sub->create_datareader(peer.Topic(topic), rq);
  ASSERT_NE(reader, nullptr);
  // Cyclone DDS: the node publishing with the sensor-data profile.
  const dds_entity_t participant = dds_create_participant(TestDomain(), nullptr, nullptr);
  const dds_entity_t t = dds_create_topic(
      participant, &sensor_msgs_msg_dds__PointCloud2__desc, topic.c_str(), nullptr, nullptr);
  const CycloneQos qos(SensorDataQos());
  const dds_entity_t writer = dds_create_writer(participant, t, qos.get(), nullptr);
  ASSERT_GT(writer, 0);

  std::vector<std::uint8_t> data(16 * 100);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 7);
  char x[] = "x", y[] = "y", z[] = "z", intensity[] = "intensity";
  sensor_msgs_msg_dds__PointField_ fields[4] = {
      {x, 0, 7, 1}, {y, 4, 7, 1}, {z, 8, 7, 1}, {intensity, 12, 7, 1}};
  char frame[] = "base";
  sensor_msgs_msg_dds__PointCloud2_ cloud{};
  cloud.header.stamp.sec = 1700000001;
  cloud.header.frame_id = frame;
  cloud.height = 1;
  cloud.width = 100;
  cloud.fields._length = cloud.fields._maximum = 4;
  cloud.fields._buffer = fields;
  cloud.point_step = 16;
  cloud.row_step = 1600;
  cloud.data._length = cloud.data._maximum = static_cast<std::uint32_t>(data.size());
  cloud.data._buffer = data.data();
  cloud.is_dense = true;

  bool got = false;
  for (int attempt = 0; attempt < 100 && !got; ++attempt) {
    ASSERT_EQ(dds_write(writer, &cloud), DDS_RETCODE_OK);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    sensor_msgs::msg::dds_::PointCloud2_ m;
    fdds::SampleInfo info;
    if (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
      EXPECT_EQ(m.header().frame_id(), "base");
      EXPECT_EQ(m.header().stamp().sec(), 1700000001);
      ASSERT_EQ(m.fields().size(), 4u);
      EXPECT_EQ(m.fields()[3].name(), "intensity");
      EXPECT_EQ(m.fields()[3].offset(), 12u);
      EXPECT_EQ(m.width(), 100u);
      EXPECT_EQ(m.data(), data);
      EXPECT_TRUE(m.is_dense());
      got = true;
    }
  }
  EXPECT_TRUE(got) << "no PointCloud2 from Cyclone DDS on " << topic << " within 5 s";
  // What Fast DDS discovered of the Cyclone writer: ROS 2's topic and type names, best effort.
  bool seen = false;
  for (const Discovery::Writer& w : discovery.writers()) {
    if (w.topic != topic) continue;
    seen = true;
    EXPECT_EQ(w.type, "sensor_msgs::msg::dds_::PointCloud2_");
    EXPECT_FALSE(w.reliable);
  }
  EXPECT_TRUE(seen) << "Fast DDS discovered no writer on " << topic;
  dds_delete(participant);
}

// A cloud as limo assemble writes it: x y z intensity (float32), time (float32), ring (uint16).
bag::PointCloud2 AssembledCloud() {
  bag::PointCloud2 c;
  c.sec = 1700000002;
  c.nsec = 5;
  c.frame_id = "base";
  c.fields = {{"x", 0, bag::PointField::kFloat32, 1},
              {"y", 4, bag::PointField::kFloat32, 1},
              {"z", 8, bag::PointField::kFloat32, 1},
              {"intensity", 12, bag::PointField::kFloat32, 1},
              {"time", 16, bag::PointField::kFloat32, 1},
              {"ring", 20, bag::PointField::kUint16, 1}};
  c.point_step = 24;
  c.width = 333;  // an odd size: the data's length is not a multiple of 4 or 8
  c.row_step = c.point_step * c.width;
  c.data.resize(c.row_step);
  for (std::size_t i = 0; i < c.data.size(); ++i) c.data[i] = static_cast<std::uint8_t>(i * 13 + 1);
  return c;
}

// What limo's own CDR encoder (the bag layer's, used for ROS 2 bags) writes is what DDS puts on
// the wire for the same message: the two stay interchangeable.
TEST(Ros2Interop, TheBagLayersCdrIsWhatDdsSerializes) {
  const std::string topic = DdsTopicName(TestTopic("/limo/points_cdr"));
  const CycloneReader node(&sensor_msgs_msg_dds__PointCloud2__desc, topic, DefaultQos());
  const dds_entity_t participant = dds_create_participant(TestDomain(), nullptr, nullptr);
  const dds_entity_t t = dds_create_topic(
      participant, &sensor_msgs_msg_dds__PointCloud2__desc, topic.c_str(), nullptr, nullptr);
  const CycloneQos qos(DefaultQos());
  const dds_entity_t writer = dds_create_writer(participant, t, qos.get(), nullptr);
  const bag::PointCloud2 cloud = AssembledCloud();
  std::vector<SerializedSample> got;
  for (int attempt = 0; attempt < 100 && got.empty(); ++attempt) {
    WritePointCloud2(writer, cloud);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    got = TakeSerialized(node.reader);
  }
  ASSERT_FALSE(got.empty());
  const std::vector<std::uint8_t> ours = bag::Encode(cloud, bag::MessageEncoding::kCdr);
  // The same bytes, but for the padding DDS may add to a multiple of 4 (said in the
  // encapsulation options' last two bits, XTypes 1.3 7.4.3.4).
  const std::vector<std::uint8_t>& wire = got.front().cdr;
  ASSERT_GE(wire.size(), ours.size());
  EXPECT_LT(wire.size() - ours.size(), 4u);
  EXPECT_EQ(wire[0], ours[0]);
  EXPECT_EQ(wire[1], ours[1]);
  EXPECT_TRUE(std::equal(ours.begin() + 4, ours.end(), wire.begin() + 4));
  EXPECT_EQ(wire[3] & 3u, wire.size() - ours.size());
  const bag::PointCloud2 back =
      bag::DecodePointCloud2Message(wire.data(), wire.size(), bag::MessageEncoding::kCdr);
  EXPECT_EQ(back.data, cloud.data);
  EXPECT_EQ(back.fields.size(), cloud.fields.size());
  dds_delete(participant);
}

// /tf_static and the latched result: a reader that joins after the one write still gets it,
// from Cyclone DDS to Fast DDS (transient local, reliable, keep last 1 on both sides).
TEST(Ros2Interop, ALatchedTransformReachesALateFastDdsReader) {
  const std::string topic = DdsTopicName(TestTopic("/tf_static"));
  const dds_entity_t participant = dds_create_participant(TestDomain(), nullptr, nullptr);
  const dds_entity_t t = dds_create_topic(
      participant, &tf2_msgs_msg_dds__TFMessage__desc, topic.c_str(), nullptr, nullptr);
  const CycloneQos qos(LatchedQos());
  const dds_entity_t writer = dds_create_writer(participant, t, qos.get(), nullptr);
  StampedTransform tf;
  tf.stamp_s = 1700000003.25;
  tf.parent = "motor";
  tf.child = "lidar";
  tf.transform = Eigen::Translation3d(0.01, -0.02, 0.03) *
                 Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  WriteTransforms(writer, {tf});
  // The late joiner.
  FastPeer peer(TestDomain(), new tf2_msgs::msg::dds_::TFMessage_PubSubType(), nullptr);
  fdds::Subscriber* sub = peer.participant()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1;
  fdds::DataReader* reader = sub->create_datareader(peer.Topic(topic), rq);
  ASSERT_NE(reader, nullptr);
  bool got = false;
  for (int attempt = 0; attempt < 100 && !got; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    tf2_msgs::msg::dds_::TFMessage_ m;
    fdds::SampleInfo info;
    if (reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
      ASSERT_EQ(m.transforms().size(), 1u);
      const auto& ts = m.transforms()[0];
      EXPECT_EQ(ts.header().frame_id(), "motor");
      EXPECT_EQ(ts.child_frame_id(), "lidar");
      EXPECT_EQ(ts.header().stamp().sec(), 1700000003);
      EXPECT_EQ(ts.header().stamp().nanosec(), 250000000u);
      EXPECT_DOUBLE_EQ(ts.transform().translation().y(), -0.02);
      const Eigen::Quaterniond q(tf.transform.rotation());
      EXPECT_NEAR(ts.transform().rotation().w(), q.w(), 1e-15);
      EXPECT_NEAR(ts.transform().rotation().x(), q.x(), 1e-15);
      got = true;
    }
  }
  EXPECT_TRUE(got) << "the late Fast DDS reader got no latched TFMessage on " << topic;
  dds_delete(participant);
}

// The node picks each input's decoder from the type its publisher announces, as `ros2 topic
// list -t` shows it: Fast DDS's writer read from Cyclone DDS's discovery, in ROS 2's names.
TEST(Ros2Interop, DiscoveryGivesTheRos2TopicTypeAndQosOfAFastDdsWriter) {
  const std::string ros_topic = TestTopic("/livox/lidar_discovered");
  FastPeer peer(TestDomain(), new livox_ros_driver2::msg::dds_::CustomMsg_PubSubType(), nullptr);
  fdds::Publisher* pub = peer.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  // A driver's sensor-data profile, as rmw_fastrtps sets it (Fast DDS's own default durability
  // is transient local).
  wq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  wq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  ASSERT_NE(pub->create_datawriter(peer.Topic(DdsTopicName(ros_topic)), wq), nullptr);
  const dds_entity_t participant = dds_create_participant(TestDomain(), nullptr, nullptr);
  bool found = false;
  for (int attempt = 0; attempt < 100 && !found; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const DiscoveredWriter& w : DiscoveredWriters(participant)) {
      if (w.topic != ros_topic) continue;
      found = true;
      EXPECT_EQ(w.type, "livox_ros_driver2/msg/CustomMsg");
      EXPECT_EQ(w.qos.reliability, QosProfile::Reliability::kBestEffort);
      EXPECT_EQ(w.qos.durability, QosProfile::Durability::kVolatile);
    }
  }
  EXPECT_TRUE(found) << "Cyclone DDS discovered no writer of " << ros_topic;
  dds_delete(participant);
}

}  // namespace
}  // namespace limo::ros2
