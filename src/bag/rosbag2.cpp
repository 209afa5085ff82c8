// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// rosbag2 bag directories without ROS 2: metadata.yaml (versions 4-9, through yaml-cpp, read and
// written as rosbag2_storage's yaml.hpp does), the directory reader (the storage files listed by
// metadata.yaml, or without it the .mcap / .db3 files found, as `ros2 bag reindex` would; split
// bags read one file after another in log-time order, merged where their time ranges overlap;
// per-message zstd compression undone) and the directory writer (one storage file and
// metadata.yaml, built in a temporary directory renamed into place by Finish()).
#include <fcntl.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "bag/rosbag2_internal.hpp"
#include "bag/storage_internal.hpp"
#include "limo/bag/mcap.hpp"
#include "limo/bag/rosbag2.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {

namespace detail {

const char kRosbag2DefaultQos[] =
    "- history: 1\n"
    "  depth: 10\n"
    "  reliability: 1\n"
    "  durability: 2\n"
    "  deadline:\n"
    "    sec: 9223372036\n"
    "    nsec: 854775807\n"
    "  lifespan:\n"
    "    sec: 9223372036\n"
    "    nsec: 854775807\n"
    "  liveliness: 1\n"
    "  liveliness_lease_duration:\n"
    "    sec: 9223372036\n"
    "    nsec: 854775807\n"
    "  avoid_ros_namespace_conventions: false";

std::string Rosbag2QosProfiles(const std::string& qos, const std::string& topic) {
  if (qos.empty()) return kRosbag2DefaultQos;
  try {
    const YAML::Node node = YAML::Load(qos);
    if (node.IsSequence()) return qos;
  } catch (const YAML::Exception&) {
  }
  throw Error(ErrorCode::kInvalidInput,
              "topic " + topic +
                  ": its qos is not rosbag2's offered_qos_profiles (a YAML list of QoS "
                  "profiles); rosbag2 would not read the bag");
}

}  // namespace detail

namespace {

namespace fs = std::filesystem;

constexpr int kMinVersion = 4;
constexpr int kMaxVersion = 9;
constexpr char kMetadataFile[] = "metadata.yaml";

// ---------------------------------------------------------------------------------------------
// metadata.yaml.
// ---------------------------------------------------------------------------------------------

/// Reads one metadata.yaml; every error names the file, the line and the key.
class MetadataReader {
 public:
  explicit MetadataReader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void Fail(const YAML::Node& at, const std::string& what) const {
    const YAML::Mark mark = at.Mark();
    const std::string line =
        mark.is_null() ? std::string() : "line " + std::to_string(mark.line + 1) + ": ";
    throw Error(ErrorCode::kParse, name_ + ": " + line + what);
  }

  /// `map[key]`, which must be there.
  YAML::Node Need(const YAML::Node& map, const char* key, const std::string& where) const {
    if (!map.IsMap()) Fail(map, where + " is not a map of keys");
    YAML::Node v = map[key];
    if (!v) Fail(map, where + " has no `" + key + "`");
    return v;
  }
  /// `map[key]` when there (an undefined node otherwise).
  YAML::Node Maybe(const YAML::Node& map, const char* key, const std::string& where) const {
    if (!map.IsMap()) Fail(map, where + " is not a map of keys");
    return map[key];
  }

  std::string String(const YAML::Node& v, const char* key) const {
    if (!v || v.IsNull()) return {};
    if (!v.IsScalar()) Fail(v, std::string("`") + key + "` must be a text");
    if (!IsText(v.Scalar())) {
      Fail(v, std::string("`") + key + "` is not UTF-8 text (it holds control or invalid bytes)");
    }
    return v.Scalar();
  }
  /// Valid UTF-8 without control characters other than tab and line breaks (what YAML allows).
  static bool IsText(const std::string& s) {
    for (std::size_t i = 0; i < s.size();) {
      const auto c = static_cast<unsigned char>(s[i]);
      if (c < 0x80) {
        if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) return false;
        ++i;
        continue;
      }
      std::size_t n = 0;
      std::uint32_t cp = 0;
      if (c >= 0xc2 && c <= 0xdf) {
        n = 1;
        cp = c & 0x1fu;
      } else if (c >= 0xe0 && c <= 0xef) {
        n = 2;
        cp = c & 0x0fu;
      } else if (c >= 0xf0 && c <= 0xf4) {
        n = 3;
        cp = c & 0x07u;
      } else {
        return false;
      }
      if (s.size() - i <= n) return false;
      for (std::size_t k = 1; k <= n; ++k) {
        const auto d = static_cast<unsigned char>(s[i + k]);
        if ((d & 0xc0u) != 0x80u) return false;
        cp = (cp << 6) | (d & 0x3fu);
      }
      if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
          (cp >= 0xd800 && cp <= 0xdfff) || cp == 0xfeff || (cp >= 0x80 && cp <= 0x9f)) {
        return false;
      }
      i += n + 1;
    }
    return true;
  }
  std::int64_t Int(const YAML::Node& v, const char* key) const {
    if (!v || v.IsNull()) return 0;
    if (v.IsScalar()) {
      std::int64_t x = 0;
      if (YAML::convert<std::int64_t>::decode(v, x)) return x;
    }
    Fail(v,
         std::string("`") + key + "` must be an integer" +
             (v.IsScalar() ? ", got '" + v.Scalar() + "'" : ""));
  }
  std::size_t Count(const YAML::Node& v, const char* key) const {
    const std::int64_t x = Int(v, key);
    if (x < 0) Fail(v, std::string("`") + key + "` must not be negative");
    return static_cast<std::size_t>(x);
  }
  /// `map[outer][inner]` as an integer (`duration: {nanoseconds: N}`); 0 when missing.
  std::int64_t Nested(const YAML::Node& map,
                      const char* outer,
                      const char* inner,
                      const std::string& where) const {
    const YAML::Node o = Maybe(map, outer, where);
    if (!o || o.IsNull()) return 0;
    return Int(Maybe(o, inner, std::string("`") + outer + "`"), inner);
  }
  YAML::Node Sequence(const YAML::Node& v, const char* key) const {
    if (v.IsNull()) return YAML::Node(YAML::NodeType::Sequence);
    if (!v.IsSequence()) Fail(v, std::string("`") + key + "` must be a list");
    return v;
  }

 private:
  std::string name_;
};

Rosbag2Topic ParseTopic(const MetadataReader& r, const YAML::Node& entry, int version) {
  Rosbag2Topic t;
  const YAML::Node m = r.Need(entry, "topic_metadata", "an entry of `topics_with_message_count`");
  t.name = r.String(r.Need(m, "name", "`topic_metadata`"), "name");
  t.type = r.String(r.Need(m, "type", "`topic_metadata` of " + t.name), "type");
  if (t.name.empty() || t.type.empty()) r.Fail(m, "a topic needs a name and a type");
  const YAML::Node format = r.Maybe(m, "serialization_format", "`topic_metadata`");
  if (format) t.serialization_format = r.String(format, "serialization_format");
  const YAML::Node qos = r.Maybe(m, "offered_qos_profiles", "`topic_metadata`");
  if (qos && !qos.IsNull()) {
    if (qos.IsScalar()) {
      t.offered_qos_profiles = r.String(qos, "offered_qos_profiles");
    } else if (qos.IsSequence()) {  // version 9
      if (qos.size() > 0) t.offered_qos_profiles = YAML::Dump(qos);
      if (!MetadataReader::IsText(t.offered_qos_profiles)) {
        r.Fail(qos, "`offered_qos_profiles` of " + t.name + " is not UTF-8 text");
      }
    } else {
      r.Fail(qos, "`offered_qos_profiles` of " + t.name + " must be a text or a list");
    }
  }
  if (version >= 7) {
    t.type_description_hash =
        r.String(r.Maybe(m, "type_description_hash", "`topic_metadata`"), "type_description_hash");
  }
  t.message_count = r.Count(r.Maybe(entry, "message_count", "a topic entry"), "message_count");
  return t;
}

Rosbag2File ParseFile(const MetadataReader& r, const YAML::Node& entry) {
  Rosbag2File f;
  f.path = r.String(r.Need(entry, "path", "an entry of `files`"), "path");
  f.starting_time_ns = r.Nested(entry, "starting_time", "nanoseconds_since_epoch", "a file");
  f.duration_ns = r.Nested(entry, "duration", "nanoseconds", "a file");
  f.message_count = r.Count(r.Maybe(entry, "message_count", "a file"), "message_count");
  return f;
}

YAML::Node TimeNode(const char* key, std::int64_t v) {
  YAML::Node n;
  n[key] = v;
  return n;
}

YAML::Node MetadataNode(const Rosbag2Metadata& m) {
  if (m.version < kMinVersion || m.version > kMaxVersion) {
    throw Error(
        ErrorCode::kInvalidInput,
        "metadata.yaml version " + std::to_string(m.version) + ": limo writes versions 4 to 9");
  }
  // The keys in the order rosbag2 writes them; a version's fields only from that version on.
  YAML::Node n;
  n["version"] = m.version;
  n["storage_identifier"] = m.storage_identifier;
  n["duration"] = TimeNode("nanoseconds", m.duration_ns);
  n["starting_time"] = TimeNode("nanoseconds_since_epoch", m.starting_time_ns);
  n["message_count"] = static_cast<std::uint64_t>(m.message_count);
  YAML::Node topics(YAML::NodeType::Sequence);
  for (const Rosbag2Topic& t : m.topics) {
    YAML::Node meta;
    meta["name"] = t.name;
    meta["type"] = t.type;
    meta["serialization_format"] = t.serialization_format;
    if (m.version < 9) {
      meta["offered_qos_profiles"] = t.offered_qos_profiles;
    } else {
      YAML::Node qos(YAML::NodeType::Sequence);
      if (!t.offered_qos_profiles.empty()) {
        try {
          qos = YAML::Load(t.offered_qos_profiles);
        } catch (const YAML::Exception&) {
          qos = YAML::Node();
        }
        if (!qos.IsSequence()) {
          throw Error(ErrorCode::kInvalidInput,
                      "metadata.yaml: the offered_qos_profiles of topic " + t.name +
                          " are not a YAML list");
        }
      }
      meta["offered_qos_profiles"] = qos;
    }
    if (m.version >= 7) meta["type_description_hash"] = t.type_description_hash;
    YAML::Node entry;
    entry["topic_metadata"] = meta;
    entry["message_count"] = static_cast<std::uint64_t>(t.message_count);
    topics.push_back(entry);
  }
  n["topics_with_message_count"] = topics;
  n["compression_format"] = m.compression_format;
  n["compression_mode"] = m.compression_mode;
  YAML::Node paths(YAML::NodeType::Sequence);
  for (const std::string& p : m.relative_file_paths) paths.push_back(p);
  n["relative_file_paths"] = paths;
  if (m.version >= 5) {
    YAML::Node files(YAML::NodeType::Sequence);
    for (const Rosbag2File& f : m.files) {
      YAML::Node e;
      e["path"] = f.path;
      e["starting_time"] = TimeNode("nanoseconds_since_epoch", f.starting_time_ns);
      e["duration"] = TimeNode("nanoseconds", f.duration_ns);
      e["message_count"] = static_cast<std::uint64_t>(f.message_count);
      files.push_back(e);
    }
    n["files"] = files;
  }
  if (m.version >= 6) n["custom_data"] = YAML::Node(YAML::NodeType::Null);
  if (m.version >= 8) n["ros_distro"] = m.ros_distro;
  return n;
}

std::string Emit(const YAML::Node& n) {
  YAML::Emitter out;
  out << n;
  if (!out.good()) {
    throw Error(ErrorCode::kInvalidInput, "metadata.yaml: cannot write: " + out.GetLastError());
  }
  return std::string(out.c_str()) + "\n";
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::kIo, "bag " + path + ": cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(ErrorCode::kIo, "bag " + path + ": cannot read");
  return s.str();
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Storage files of a directory.
// ---------------------------------------------------------------------------------------------

/// Natural order: digit runs compare as numbers (bag_2 before bag_10).
bool NaturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
    const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
    if (da && db) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei])) != 0) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej])) != 0) ++ej;
      std::size_t zi = i, zj = j;  // leading zeros do not count
      while (zi + 1 < ei && a[zi] == '0') ++zi;
      while (zj + 1 < ej && b[zj] == '0') ++zj;
      if (ei - zi != ej - zj) return ei - zi < ej - zj;
      const int c = a.compare(zi, ei - zi, b, zj, ej - zj);
      if (c != 0) return c < 0;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
  return a < b;
}

/// The .mcap and .db3 files of a directory, in natural name order.
std::vector<std::string> StorageFilesIn(const std::string& directory) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(directory, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string ext = p.extension().string();
    if ((ext == ".mcap" || ext == ".db3") && fs::is_regular_file(p, ec)) {
      names.push_back(p.filename().string());
    }
  }
  if (ec) throw Error(ErrorCode::kIo, "bag " + directory + ": cannot list: " + ec.message());
  std::sort(names.begin(), names.end(), NaturalLess);
  return names;
}

/// The storage of one file, from its first bytes.
StorageFormat FileFormat(const std::string& bag, const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ErrorCode::kIo, "bag " + bag + ": cannot open " + file);
  std::uint8_t head[16] = {};
  in.read(reinterpret_cast<char*>(head), sizeof(head));
  const auto got = static_cast<std::size_t>(in.gcount());
  if (HasMcapMagic(head, got)) return StorageFormat::kMcap;
  if (HasSqlite3Magic(head, got)) return StorageFormat::kSqlite3;
  throw Error(ErrorCode::kParse,
              "bag " + bag + ": " + file +
                  (got == 0 ? " is empty" : " is neither an MCAP file nor a sqlite3 database"));
}

StorageFormat IdentifierFormat(const std::string& name, const std::string& id) {
  if (id == "sqlite3") return StorageFormat::kSqlite3;
  if (id == "mcap") return StorageFormat::kMcap;
  throw Error(ErrorCode::kParse,
              name + ": storage_identifier '" + id +
                  "'; limo reads the rosbag2 storages 'sqlite3' and 'mcap'");
}

void CheckCompression(const std::string& name, const Rosbag2Metadata& m, bool* per_message) {
  const std::string mode = Upper(m.compression_mode);
  *per_message = false;
  if (mode.empty() || mode == "NONE") return;
  if (m.compression_format != "zstd") {
    throw Error(ErrorCode::kParse,
                name + ": compression_format '" + m.compression_format +
                    "'; rosbag2 compresses with zstd only, and so limo reads zstd only");
  }
  if (mode == "MESSAGE") {
    *per_message = true;
    return;
  }
  if (mode == "FILE") {
    throw Error(ErrorCode::kParse,
                name +
                    ": the bag is compressed as whole files (compression_mode FILE, files such "
                    "as " +
                    (m.relative_file_paths.empty() ? std::string("x.db3.zstd")
                                                   : m.relative_file_paths.front()) +
                    "); limo does not read them: run `ros2 bag decompress`, or decompress each "
                    "file with `zstd -d` and move metadata.yaml away (limo then reads the "
                    ".mcap/.db3 files it finds)");
  }
  throw Error(ErrorCode::kParse,
              name + ": compression_mode '" + m.compression_mode +
                  "'; rosbag2 writes none, FILE or MESSAGE");
}

// ---------------------------------------------------------------------------------------------
// The directory reader.
// ---------------------------------------------------------------------------------------------

class Rosbag2Source final : public MessageSource {
 public:
  explicit Rosbag2Source(const std::string& path);

  StorageFormat format() const override { return format_; }
  const std::string& path() const override { return path_; }
  std::uint64_t file_bytes() const override { return bytes_; }
  const std::vector<StoredTopic>& topics() const override { return topics_; }
  std::vector<std::string> warnings() const override;
  void Read(const std::vector<std::size_t>& topics,
            std::int64_t begin_ns,
            std::int64_t end_ns,
            const MessageCallback& f) const override;
  std::size_t Count(const std::vector<std::size_t>& topics,
                    std::int64_t begin_ns,
                    std::int64_t end_ns) const override;

 private:
  struct Part {
    std::string file;
    std::unique_ptr<MessageSource> source;
    std::vector<std::size_t> to_bag;  // the part's topic index -> the bag's
  };
  /// A part's share of a read: its topics and its time range among them.
  struct Share {
    std::size_t part = 0;
    std::vector<std::size_t> topics;  // the part's indices (empty: all of them)
    std::int64_t first = 0, last = 0;
  };

  std::size_t TopicIndex(const StoredTopic& t);
  void AddPart(const std::string& file, StorageFormat expected, bool check);
  /// Delivers one message of `part`, its topic mapped and its bytes decompressed.
  bool Deliver(std::size_t part,
               const StoredMessage& m,
               std::vector<std::uint8_t>* buffer,
               const MessageCallback& f) const;
  /// Messages of several parts whose ranges overlap in [lo, hi], merged in log-time order.
  bool Merge(const std::vector<const Share*>& shares,
             std::int64_t lo,
             std::int64_t hi,
             std::vector<std::uint8_t>* buffer,
             const MessageCallback& f) const;

  std::string path_;
  StorageFormat format_ = StorageFormat::kSqlite3;
  std::uint64_t bytes_ = 0;
  bool zstd_messages_ = false;
  std::vector<Part> parts_;
  std::vector<StoredTopic> topics_;
  std::map<std::pair<std::string, std::string>, std::size_t> index_;  // (name, type)
  std::vector<std::string> warnings_;
};

std::size_t Rosbag2Source::TopicIndex(const StoredTopic& t) {
  const auto key = std::make_pair(t.name, t.type);
  const auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  index_.emplace(key, topics_.size());
  StoredTopic copy = t;
  copy.messages = 0;
  copy.first_ns = copy.last_ns = 0;
  topics_.push_back(copy);
  return topics_.size() - 1;
}

void Rosbag2Source::AddPart(const std::string& file, StorageFormat expected, bool check) {
  const StorageFormat f = FileFormat(path_, file);
  if (check && f != expected) {
    warnings_.push_back("bag " + path_ + ": " + file + " is " + ToString(f) +
                        " although metadata.yaml says " + ToString(expected) +
                        "; read as its content says");
  }
  Part p;
  p.file = file;
  p.source = f == StorageFormat::kMcap ? OpenMcap(file) : OpenSqlite3(file);
  bytes_ += p.source->file_bytes();
  for (const StoredTopic& t : p.source->topics()) {
    const std::size_t i = TopicIndex(t);
    StoredTopic& b = topics_[i];
    if (b.definition.empty()) b.definition = t.definition;
    if (!t.qos.empty()) b.qos = t.qos;
    if (t.messages > 0) {
      b.first_ns = b.messages == 0 ? t.first_ns : std::min(b.first_ns, t.first_ns);
      b.last_ns = b.messages == 0 ? t.last_ns : std::max(b.last_ns, t.last_ns);
      b.messages += t.messages;
    }
    p.to_bag.push_back(i);
  }
  parts_.push_back(std::move(p));
}

Rosbag2Source::Rosbag2Source(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) throw Error(ErrorCode::kIo, "bag " + path + ": not a directory");
  const fs::path dir(path);
  const fs::path meta = dir / kMetadataFile;
  if (fs::exists(meta, ec)) {
    const std::string name = meta.string();
    const Rosbag2Metadata m = ParseRosbag2Metadata(ReadText(name), name);
    format_ = IdentifierFormat(name, m.storage_identifier);
    CheckCompression(name, m, &zstd_messages_);
    if (m.relative_file_paths.empty()) {
      throw Error(ErrorCode::kParse, name + ": `relative_file_paths` lists no storage file");
    }
    // The bag's own topic order first (so the sqlite3 and MCAP copies of a recording agree),
    // then what only the storage files declare.
    for (const Rosbag2Topic& t : m.topics) {
      if (t.serialization_format != "cdr") continue;
      StoredTopic s;
      s.name = t.name;
      s.type = t.type;
      s.encoding = MessageEncoding::kCdr;
      s.qos = t.offered_qos_profiles;
      TopicIndex(s);
    }
    for (const std::string& rel : m.relative_file_paths) {
      const fs::path file = fs::path(rel).is_absolute() ? fs::path(rel) : dir / rel;
      if (!fs::exists(file, ec)) {
        throw Error(ErrorCode::kParse,
                    name + ": lists the storage file " + rel + ", which is missing (" +
                        file.string() +
                        "); the bag is incomplete (move metadata.yaml away to read the files "
                        "that are there)");
      }
      AddPart(file.string(), format_, true);
    }
    std::size_t total = 0;
    for (const StoredTopic& t : topics_) total += t.messages;
    if (total != m.message_count) {
      warnings_.push_back("bag " + path + ": metadata.yaml counts " +
                          std::to_string(m.message_count) + " messages, the storage files hold " +
                          std::to_string(total) + " (read as the files say)");
    }
    return;
  }
  const std::vector<std::string> files = StorageFilesIn(path);
  if (files.empty()) {
    throw Error(ErrorCode::kParse,
                "bag " + path +
                    ": not a rosbag2 directory: no metadata.yaml and no .mcap or .db3 "
                    "file");
  }
  for (const std::string& f : files) AddPart((dir / f).string(), format_, false);
  format_ = FileFormat(path_, parts_.front().file);
  warnings_.push_back("bag " + path + ": no metadata.yaml; read the " +
                      std::to_string(files.size()) +
                      " storage files found (as `ros2 bag reindex` would)");
}

std::vector<std::string> Rosbag2Source::warnings() const {
  std::vector<std::string> all = warnings_;
  for (const Part& p : parts_) {
    for (std::string& w : p.source->warnings()) all.push_back(std::move(w));
  }
  return all;
}

bool Rosbag2Source::Deliver(std::size_t part,
                            const StoredMessage& m,
                            std::vector<std::uint8_t>* buffer,
                            const MessageCallback& f) const {
  StoredMessage out = m;
  out.topic = parts_[part].to_bag[m.topic];
  if (zstd_messages_) {
    const unsigned long long n = ZSTD_getFrameContentSize(m.data, m.size);
    const std::string where = "bag " + path_ + ": a message of " + topics_[out.topic].name +
                              " at " + std::to_string(m.log_ns) + " ns in " + parts_[part].file;
    if (n == ZSTD_CONTENTSIZE_ERROR) {
      throw Error(ErrorCode::kParse, where + " is not zstd-compressed (compression_mode MESSAGE)");
    }
    if (n == ZSTD_CONTENTSIZE_UNKNOWN) {
      throw Error(ErrorCode::kParse,
                  where + ": its zstd frame does not record its size (rosbag2's do)");
    }
    // A zstd block of at most 128 KiB takes at least 4 bytes: a larger claim is corrupt.
    const unsigned long long limit = 32768ull * m.size + 1024;
    if (n > limit || n > (1ull << 32)) {
      throw Error(ErrorCode::kParse,
                  where + ": its zstd frame claims " + std::to_string(n) + " bytes from " +
                      std::to_string(m.size));
    }
    buffer->resize(static_cast<std::size_t>(n));
    const std::size_t got = ZSTD_decompress(buffer->data(), buffer->size(), m.data, m.size);
    if (ZSTD_isError(got) != 0 || got != n) {
      throw Error(
          ErrorCode::kParse,
          where + ": zstd: " + (ZSTD_isError(got) != 0 ? ZSTD_getErrorName(got) : "short frame"));
    }
    out.data = buffer->data();
    out.size = buffer->size();
  }
  return f(out);
}

bool Rosbag2Source::Merge(const std::vector<const Share*>& shares,
                          std::int64_t lo,
                          std::int64_t hi,
                          std::vector<std::uint8_t>* buffer,
                          const MessageCallback& f) const {
  constexpr std::size_t kMergeMessages = 4096;  // messages held at once
  std::size_t n = 0;
  for (const Share* s : shares) n += parts_[s->part].source->Count(s->topics, lo, hi);
  if (n == 0) return true;
  if (n > kMergeMessages && lo < hi) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    return Merge(shares, lo, mid, buffer, f) && Merge(shares, mid + 1, hi, buffer, f);
  }
  struct Held {
    std::int64_t log_ns, publish_ns;
    std::size_t part, topic;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Held> held;
  for (const Share* s : shares) {
    parts_[s->part].source->Read(s->topics, lo, hi, [&](const StoredMessage& m) {
      held.push_back({m.log_ns,
                      m.publish_ns,
                      s->part,
                      m.topic,
                      std::vector<std::uint8_t>(m.data, m.data + m.size)});
      return true;
    });
  }
  std::stable_sort(held.begin(), held.end(), [](const Held& a, const Held& b) {
    return a.log_ns != b.log_ns ? a.log_ns < b.log_ns : a.part < b.part;
  });
  for (const Held& h : held) {
    StoredMessage m;
    m.topic = h.topic;
    m.log_ns = h.log_ns;
    m.publish_ns = h.publish_ns;
    m.data = h.bytes.data();
    m.size = h.bytes.size();
    if (!Deliver(h.part, m, buffer, f)) return false;
  }
  return true;
}

void Rosbag2Source::Read(const std::vector<std::size_t>& topics,
                         std::int64_t begin_ns,
                         std::int64_t end_ns,
                         const MessageCallback& f) const {
  for (const std::size_t t : topics) {
    if (t >= topics_.size()) {
      throw Error(ErrorCode::kInvalidInput,
                  "bag " + path_ + ": no topic " + std::to_string(t) + " (it has " +
                      std::to_string(topics_.size()) + ")");
    }
  }
  if (begin_ns > end_ns) return;
  std::vector<bool> wanted(topics_.size(), topics.empty());
  for (const std::size_t t : topics) wanted[t] = true;
  // Each part's share: its wanted topics and their time range within the window.
  std::vector<Share> shares;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    const Part& p = parts_[i];
    Share s;
    s.part = i;
    bool any = false;
    for (std::size_t k = 0; k < p.to_bag.size(); ++k) {
      if (!wanted[p.to_bag[k]]) continue;
      if (!topics.empty()) s.topics.push_back(k);
      const StoredTopic& t = p.source->topics()[k];
      if (t.messages == 0) continue;
      s.first = any ? std::min(s.first, t.first_ns) : t.first_ns;
      s.last = any ? std::max(s.last, t.last_ns) : t.last_ns;
      any = true;
    }
    if (!any || (!topics.empty() && s.topics.empty())) continue;
    s.first = std::max(s.first, begin_ns);
    s.last = std::min(s.last, end_ns);
    if (s.first > s.last) continue;  // outside the window
    shares.push_back(std::move(s));
  }
  std::vector<std::uint8_t> buffer;
  bool sequential = true;  // no part starts before an earlier one ends
  for (std::size_t i = 1, ended = 0; i < shares.size(); ++i) {
    if (shares[i - 1].last > shares[ended].last) ended = i - 1;
    if (shares[i].first < shares[ended].last) sequential = false;
  }
  if (sequential) {  // split files follow one another in time: one after the other
    for (const Share& s : shares) {
      bool go = true;
      parts_[s.part].source->Read(s.topics, s.first, s.last, [&](const StoredMessage& m) {
        go = Deliver(s.part, m, &buffer, f);
        return go;
      });
      if (!go) return;
    }
    return;
  }
  // Overlapping ranges: cut the time axis where a part starts or ends; a piece covered by one
  // part streams from it, a piece covered by several is merged.
  std::vector<std::int64_t> cuts;
  std::int64_t last = std::numeric_limits<std::int64_t>::min();
  for (const Share& s : shares) {
    cuts.push_back(s.first);
    if (s.last < std::numeric_limits<std::int64_t>::max()) cuts.push_back(s.last + 1);
    last = std::max(last, s.last);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  for (std::size_t k = 0; k < cuts.size(); ++k) {
    const std::int64_t lo = cuts[k];
    if (lo > last) break;
    const std::int64_t hi = k + 1 < cuts.size() ? cuts[k + 1] - 1 : last;
    std::vector<const Share*> active;
    for (const Share& s : shares) {
      if (s.first <= lo && s.last >= hi) active.push_back(&s);
    }
    if (active.empty()) continue;
    if (active.size() == 1) {
      bool go = true;
      const Share& s = *active.front();
      parts_[s.part].source->Read(s.topics, lo, hi, [&](const StoredMessage& m) {
        go = Deliver(s.part, m, &buffer, f);
        return go;
      });
      if (!go) return;
    } else if (!Merge(active, lo, hi, &buffer, f)) {
      return;
    }
  }
}

std::size_t Rosbag2Source::Count(const std::vector<std::size_t>& topics,
                                 std::int64_t begin_ns,
                                 std::int64_t end_ns) const {
  std::vector<bool> wanted(topics_.size(), topics.empty());
  for (const std::size_t t : topics) {
    if (t >= topics_.size()) {
      throw Error(ErrorCode::kInvalidInput,
                  "bag " + path_ + ": no topic " + std::to_string(t) + " (it has " +
                      std::to_string(topics_.size()) + ")");
    }
    wanted[t] = true;
  }
  std::size_t n = 0;
  for (const Part& p : parts_) {
    std::vector<std::size_t> mine;
    for (std::size_t k = 0; k < p.to_bag.size(); ++k) {
      if (wanted[p.to_bag[k]]) mine.push_back(k);
    }
    if (mine.empty()) continue;
    if (topics.empty()) mine.clear();
    n += p.source->Count(mine, begin_ns, end_ns);
  }
  return n;
}

// ---------------------------------------------------------------------------------------------
// The directory writer.
// ---------------------------------------------------------------------------------------------

class Rosbag2Sink final : public MessageSink {
 public:
  Rosbag2Sink(const std::string& path, StorageFormat format, const SinkOptions& options);
  ~Rosbag2Sink() override;
  std::size_t AddTopic(const StoredTopic& topic) override;
  void Write(std::size_t topic,
             std::int64_t log_ns,
             std::int64_t publish_ns,
             const std::uint8_t* data,
             std::size_t size) override;
  void Finish() override;

 private:
  struct Topic {
    StoredTopic topic;
    std::size_t storage_id = 0;
  };
  std::string path_;
  StorageFormat format_;
  fs::path temp_;
  std::string file_name_;
  std::unique_ptr<MessageSink> storage_;
  std::vector<Topic> topics_;
  bool finished_ = false;
};

Rosbag2Sink::Rosbag2Sink(const std::string& path, StorageFormat format, const SinkOptions& options)
    : path_(path), format_(format) {
  if (format != StorageFormat::kMcap && format != StorageFormat::kSqlite3) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path + ": a rosbag2 directory holds MCAP or sqlite3 storage, not " +
                    ToString(format));
  }
  std::error_code ec;
  if (fs::exists(path, ec) || fs::is_symlink(path, ec)) {
    throw Error(ErrorCode::kIo, "bag " + path + ": exists already; limo does not overwrite a bag");
  }
  fs::path target = fs::path(path).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // a trailing '/'
  std::string base = target.filename().string();
  if (base.empty() || base == "." || base == "..") base = "bag";
  file_name_ = base + (format == StorageFormat::kMcap ? "_0.mcap" : "_0.db3");
  std::random_device rd;
  for (int attempt = 0;; ++attempt) {
    char suffix[16];
    std::snprintf(suffix, sizeof(suffix), "%08x", static_cast<unsigned>(rd()));
    temp_ = target.string() + ".partial-" + suffix;
    if (fs::create_directory(temp_, ec)) break;
    if (ec || attempt >= 16) {
      throw Error(ErrorCode::kIo,
                  "bag " + path + ": cannot create the directory " + temp_.string() +
                      (ec ? ": " + ec.message() : std::string()));
    }
  }
  try {
    SinkOptions inner = options;
    inner.rosbag2_directory = false;
    const std::string file = (temp_ / file_name_).string();
    storage_ =
        format == StorageFormat::kMcap ? CreateMcap(file, inner) : CreateSqlite3(file, inner);
  } catch (...) {
    fs::remove_all(temp_, ec);
    throw;
  }
}

Rosbag2Sink::~Rosbag2Sink() {
  if (finished_) return;
  storage_.reset();  // removes its own temporary file
  std::error_code ec;
  fs::remove_all(temp_, ec);
}

std::size_t Rosbag2Sink::AddTopic(const StoredTopic& topic) {
  if (finished_) throw Error(ErrorCode::kInvalidInput, "bag " + path_ + ": finished already");
  if (topic.encoding != MessageEncoding::kCdr) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": topic " + topic.name +
                    " holds ROS 1 messages; a rosbag2 bag stores CDR (ROS 2) messages");
  }
  StoredTopic t = topic;
  t.qos = detail::Rosbag2QosProfiles(topic.qos, topic.name);
  if (topic.qos.empty() && topic.latched) {
    // a latched ROS 1 topic (/tf_static, a map): transient local, keep last 1, as ROS 2 offers it
    const auto swap = [&](const std::string& from, const std::string& to) {
      const std::size_t at = t.qos.find(from);
      if (at != std::string::npos) t.qos.replace(at, from.size(), to);
    };
    swap("depth: 10", "depth: 1");
    swap("durability: 2", "durability: 1");
  }
  t.messages = 0;
  t.first_ns = t.last_ns = 0;
  const std::size_t id = storage_->AddTopic(t);
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].topic.name == t.name && topics_[i].topic.type == t.type) return i;
  }
  topics_.push_back({t, id});
  return topics_.size() - 1;
}

void Rosbag2Sink::Write(std::size_t topic,
                        std::int64_t log_ns,
                        std::int64_t publish_ns,
                        const std::uint8_t* data,
                        std::size_t size) {
  if (finished_) throw Error(ErrorCode::kInvalidInput, "bag " + path_ + ": finished already");
  if (topic >= topics_.size()) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": no topic " + std::to_string(topic) + " was added");
  }
  storage_->Write(topics_[topic].storage_id, log_ns, publish_ns, data, size);
  StoredTopic& t = topics_[topic].topic;
  if (t.messages == 0 || log_ns < t.first_ns) t.first_ns = log_ns;
  if (t.messages == 0 || log_ns > t.last_ns) t.last_ns = log_ns;
  ++t.messages;
}

void Rosbag2Sink::Finish() {
  if (finished_) return;
  storage_->Finish();
  Rosbag2Metadata m;
  // Jazzy's version for MCAP; for sqlite3 the newest that Humble (sqlite3's users) parses.
  m.version = format_ == StorageFormat::kMcap ? 9 : 5;
  m.storage_identifier = format_ == StorageFormat::kMcap ? "mcap" : "sqlite3";
  m.relative_file_paths = {file_name_};
  bool any = false;
  std::int64_t first = 0, last = 0;
  for (const Topic& x : topics_) {
    const StoredTopic& t = x.topic;
    Rosbag2Topic r;
    r.name = t.name;
    r.type = t.type;
    r.offered_qos_profiles = t.qos;
    r.message_count = t.messages;
    m.topics.push_back(r);
    m.message_count += t.messages;
    if (t.messages == 0) continue;
    first = any ? std::min(first, t.first_ns) : t.first_ns;
    last = any ? std::max(last, t.last_ns) : t.last_ns;
    any = true;
  }
  m.starting_time_ns = first;
  m.duration_ns = last - first;
  m.files.push_back({file_name_, first, last - first, m.message_count});
  const std::string text = WriteRosbag2Metadata(m);
  const fs::path meta = temp_ / kMetadataFile;
  {
    std::ofstream out(meta, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw Error(ErrorCode::kIo, "bag " + path_ + ": cannot write " + meta.string());
  }
  // On disk before the directory gets its final name.
  const int fd = ::open(meta.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw Error(ErrorCode::kIo, "bag " + path_ + ": cannot flush " + meta.string() + " to disk");
  }
  ::close(fd);
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    throw Error(ErrorCode::kIo, "bag " + path_ + ": appeared while writing; not overwritten");
  }
  fs::rename(temp_, path_, ec);
  if (ec) {
    throw Error(ErrorCode::kIo,
                "bag " + path_ + ": cannot rename " + temp_.string() + " to it: " + ec.message());
  }
  finished_ = true;
}

}  // namespace

namespace detail {

std::string WriteRosbag2MetadataBody(const Rosbag2Metadata& m) { return Emit(MetadataNode(m)); }

StorageFormat Rosbag2DirectoryFormat(const std::string& directory) {
  std::error_code ec;
  const fs::path meta = fs::path(directory) / kMetadataFile;
  if (fs::exists(meta, ec)) {
    const std::string name = meta.string();
    return IdentifierFormat(name, ParseRosbag2Metadata(ReadText(name), name).storage_identifier);
  }
  const std::vector<std::string> files = StorageFilesIn(directory);
  if (files.empty()) {
    throw Error(ErrorCode::kParse,
                "bag " + directory +
                    ": not a rosbag2 directory: no metadata.yaml and no .mcap or .db3 file");
  }
  return FileFormat(directory, (fs::path(directory) / files.front()).string());
}

}  // namespace detail

Rosbag2Metadata ParseRosbag2Metadata(const std::string& text, const std::string& name) {
  const MetadataReader r(name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse,
                name + ": line " + std::to_string(e.mark.line + 1) + ": not YAML: " + e.msg);
  }
  try {
    if (!root.IsMap() || !root["rosbag2_bagfile_information"]) {
      throw Error(ErrorCode::kParse,
                  name + ": not a rosbag2 metadata.yaml (no `rosbag2_bagfile_information`)");
    }
    const YAML::Node info = root["rosbag2_bagfile_information"];
    const std::string where = "`rosbag2_bagfile_information`";
    Rosbag2Metadata m;
    const YAML::Node version = r.Need(info, "version", where);
    const std::int64_t v = r.Int(version, "version");
    if (v < kMinVersion || v > kMaxVersion) {
      r.Fail(version,
             "metadata version " + std::to_string(v) + "; limo reads versions " +
                 std::to_string(kMinVersion) + " to " + std::to_string(kMaxVersion));
    }
    m.version = static_cast<int>(v);
    m.storage_identifier =
        r.String(r.Need(info, "storage_identifier", where), "storage_identifier");
    const YAML::Node paths =
        r.Sequence(r.Need(info, "relative_file_paths", where), "relative_file_paths");
    for (const YAML::Node& p : paths) m.relative_file_paths.push_back(r.String(p, "path"));
    m.duration_ns = r.Nested(info, "duration", "nanoseconds", where);
    m.starting_time_ns = r.Nested(info, "starting_time", "nanoseconds_since_epoch", where);
    m.message_count = r.Count(r.Maybe(info, "message_count", where), "message_count");
    const YAML::Node topics =
        r.Sequence(r.Need(info, "topics_with_message_count", where), "topics_with_message_count");
    for (const YAML::Node& t : topics) m.topics.push_back(ParseTopic(r, t, m.version));
    m.compression_format =
        r.String(r.Maybe(info, "compression_format", where), "compression_format");
    m.compression_mode = r.String(r.Maybe(info, "compression_mode", where), "compression_mode");
    const YAML::Node files = r.Maybe(info, "files", where);
    if (m.version >= 5 && files) {
      for (const YAML::Node& f : r.Sequence(files, "files")) m.files.push_back(ParseFile(r, f));
    }
    m.ros_distro = r.String(r.Maybe(info, "ros_distro", where), "ros_distro");
    return m;
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse,
                name + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

std::string WriteRosbag2Metadata(const Rosbag2Metadata& m) {
  YAML::Node root;
  root["rosbag2_bagfile_information"] = MetadataNode(m);
  return Emit(root);
}

std::unique_ptr<MessageSource> OpenRosbag2Directory(const std::string& path) {
  return std::make_unique<Rosbag2Source>(path);
}

std::unique_ptr<MessageSink> CreateRosbag2Directory(const std::string& path,
                                                    StorageFormat format,
                                                    const SinkOptions& options) {
  return std::make_unique<Rosbag2Sink>(path, format, options);
}

}  // namespace limo::bag
