// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// rosbag2's sqlite3 storage (`.db3`) through libsqlite3's C API, without ROS 2. The reader opens
// the file read-only and immutable (no journal or lock file appears beside the bag, so a bag on a
// read-only filesystem reads), takes the topics, their message definitions and per-topic counts
// and time ranges at open (one GROUP BY over the timestamp index), and streams the messages of a
// read one row at a time. It reads every schema rosbag2 wrote: Foxy's (topics without
// offered_qos_profiles), Galactic's and Humble's (topics, messages; schema version 3 adds the
// `schema` and `metadata` tables) and Iron's to Jazzy's (schema version 4: message_definitions
// and topics.type_description_hash). The writer writes schema version 4 exactly as rosbag2's
// sqlite3 plugin creates it, under `<path>.partial`, renamed by Finish().
#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "bag/rosbag2_internal.hpp"
#include "limo/bag/rosbag2.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace {

namespace fs = std::filesystem;

struct DbClose {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
struct StmtFinalize {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Db = std::unique_ptr<sqlite3, DbClose>;
using Stmt = std::unique_ptr<sqlite3_stmt, StmtFinalize>;

/// The error class of a sqlite3 result: a damaged file is kParse, the filesystem kIo.
ErrorCode CodeOf(int rc) {
  if (rc == SQLITE_IOERR_SHORT_READ) return ErrorCode::kParse;  // a truncated file
  switch (rc & 0xff) {
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_FULL:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_NOMEM:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorCode::kIo;
    default:
      return ErrorCode::kParse;
  }
}

[[noreturn]] void ThrowSqlite(const std::string& path,
                              sqlite3* db,
                              int rc,
                              const std::string& what) {
  std::string detail = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int primary = rc & 0xff;
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT || rc == SQLITE_IOERR_SHORT_READ) {
    detail +=
        " (the file is truncated or damaged; `sqlite3 <file> .recover | sqlite3 "
        "fixed.db3` may rescue the messages it still holds)";
  }
  throw Error(CodeOf(rc), "bag " + path + ": " + what + ": " + detail);
}

/// A `file:` URI for sqlite3_open_v2: every byte outside the unreserved set percent-encoded.
std::string FileUri(const std::string& path, const char* query) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string uri = "file:";
  for (const unsigned char c : fs::absolute(path).string()) {
    if (std::isalnum(c) != 0 || c == '/' || c == '.' || c == '_' || c == '-' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += kHex[c >> 4];
      uri += kHex[c & 15];
    }
  }
  return uri + query;
}

std::string ColumnText(sqlite3_stmt* s, int i) {
  const unsigned char* t = sqlite3_column_text(s, i);
  if (t == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(t),
                     static_cast<std::size_t>(sqlite3_column_bytes(s, i)));
}

// ---------------------------------------------------------------------------------------------
// Reader.
// ---------------------------------------------------------------------------------------------

class Sqlite3Source final : public MessageSource {
 public:
  explicit Sqlite3Source(const std::string& path);

  StorageFormat format() const override { return StorageFormat::kSqlite3; }
  const std::string& path() const override { return path_; }
  std::uint64_t file_bytes() const override { return bytes_; }
  const std::vector<StoredTopic>& topics() const override { return topics_; }
  std::vector<std::string> warnings() const override { return warnings_; }
  void Read(const std::vector<std::size_t>& topics,
            std::int64_t begin_ns,
            std::int64_t end_ns,
            const MessageCallback& f) const override;
  std::size_t Count(const std::vector<std::size_t>& topics,
                    std::int64_t begin_ns,
                    std::int64_t end_ns) const override;

 private:
  Stmt Prepare(const std::string& sql, const std::string& what) const;
  /// Steps `s` once: true for a row, false when done; throws on an error.
  bool Step(sqlite3_stmt* s, const std::string& what) const;
  std::set<std::string> Names(const std::string& sql, int column) const;
  /// ` AND topic_id IN (...)` for `topics` (empty: every readable topic; nothing when every
  /// row belongs to one).
  std::string TopicClause(const std::vector<std::size_t>& topics) const;

  std::string path_;
  std::uint64_t bytes_ = 0;
  Db db_;
  std::vector<StoredTopic> topics_;
  std::vector<std::int64_t> ids_;                        // topics.id of each topic
  std::unordered_map<std::int64_t, std::size_t> index_;  // topics.id -> index
  bool every_row_readable_ = true;  // no skipped topic, no message of an unknown topic id
  std::vector<std::string> warnings_;
};

Sqlite3Source::Sqlite3Source(const std::string& path) : path_(path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::kIo, "bag " + path + ": no such file");
  if (!fs::is_regular_file(path, ec)) {
    throw Error(ErrorCode::kIo, "bag " + path + ": not a regular file");
  }
  bytes_ = fs::file_size(path, ec);
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(ErrorCode::kIo, "bag " + path + ": cannot open for reading");
    char head[16] = {};
    in.read(head, sizeof(head));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) throw Error(ErrorCode::kParse, "bag " + path + ": the file is empty");
    if (!HasSqlite3Magic(reinterpret_cast<const std::uint8_t*>(head), got)) {
      throw Error(ErrorCode::kParse,
                  "bag " + path +
                      ": not a sqlite3 database (it does not start with \"SQLite format 3\"), "
                      "so not a rosbag2 .db3 file");
    }
  }
  // immutable=1: no lock, journal or WAL file is created or looked for (a read never writes).
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(
      FileUri(path, "?immutable=1").c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
  db_.reset(raw);
  if (rc != SQLITE_OK) ThrowSqlite(path, raw, rc, "cannot open the sqlite3 database");
  if (fs::exists(path + "-wal", ec) && fs::file_size(path + "-wal", ec) > 0) {
    warnings_.push_back("bag " + path + ": a write-ahead log " + path +
                        "-wal lies beside it (an interrupted recording?); the messages only in "
                        "that log are not read (open the file once with sqlite3 to merge it)");
  }

  const std::set<std::string> tables =
      Names("SELECT name FROM sqlite_master WHERE type = 'table'", 0);
  for (const char* needed : {"topics", "messages"}) {
    if (tables.count(needed) == 0) {
      throw Error(ErrorCode::kParse,
                  "bag " + path + ": a sqlite3 database but not a rosbag2 bag: it has no `" +
                      needed + "` table");
    }
  }
  const std::set<std::string> topic_columns = Names("PRAGMA table_info(topics)", 1);
  for (const char* needed : {"id", "name", "type", "serialization_format"}) {
    if (topic_columns.count(needed) == 0) {
      throw Error(ErrorCode::kParse,
                  "bag " + path + ": the `topics` table has no `" + needed + "` column");
    }
  }
  const std::set<std::string> message_columns = Names("PRAGMA table_info(messages)", 1);
  for (const char* needed : {"id", "topic_id", "timestamp", "data"}) {
    if (message_columns.count(needed) == 0) {
      throw Error(ErrorCode::kParse,
                  "bag " + path + ": the `messages` table has no `" + needed + "` column");
    }
  }

  // Message definitions by type (schema version 4; Humble's files have none).
  std::map<std::string, std::string> definitions;
  if (tables.count("message_definitions") != 0) {
    Stmt s = Prepare(
        "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions "
        "ORDER BY id",
        "reading the message definitions");
    while (Step(s.get(), "reading the message definitions")) {
      if (ColumnText(s.get(), 1) == "ros2msg") {
        definitions.emplace(ColumnText(s.get(), 0), ColumnText(s.get(), 2));
      }
    }
  }

  const bool has_qos = topic_columns.count("offered_qos_profiles") != 0;
  Stmt s = Prepare(std::string("SELECT id, name, type, serialization_format") +
                       (has_qos ? ", offered_qos_profiles" : "") + " FROM topics ORDER BY id",
                   "reading the topics");
  while (Step(s.get(), "reading the topics")) {
    StoredTopic t;
    const std::int64_t id = sqlite3_column_int64(s.get(), 0);
    t.name = ColumnText(s.get(), 1);
    t.type = ColumnText(s.get(), 2);
    const std::string serialization = ColumnText(s.get(), 3);
    if (has_qos) t.qos = ColumnText(s.get(), 4);
    if (serialization != "cdr") {
      warnings_.push_back("bag " + path + ": topic " + t.name + " (" + t.type +
                          ") is serialised as '" + serialization +
                          "', not 'cdr'; its messages are skipped");
      every_row_readable_ = false;
      continue;
    }
    t.encoding = MessageEncoding::kCdr;
    const auto d = definitions.find(t.type);
    if (d != definitions.end()) t.definition = d->second;
    if (!index_.emplace(id, topics_.size()).second) {
      throw Error(ErrorCode::kParse,
                  "bag " + path + ": two topics share the id " + std::to_string(id));
    }
    ids_.push_back(id);
    topics_.push_back(std::move(t));
  }

  // Counts and time ranges in one pass over the timestamp index.
  Stmt g = Prepare(
      "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id",
      "counting the messages");
  std::size_t orphans = 0;
  while (Step(g.get(), "counting the messages")) {
    const std::int64_t id = sqlite3_column_int64(g.get(), 0);
    const auto n = static_cast<std::size_t>(sqlite3_column_int64(g.get(), 1));
    const auto it = index_.find(id);
    if (it == index_.end()) {
      orphans += n;
      continue;
    }
    StoredTopic& t = topics_[it->second];
    t.messages = n;
    t.first_ns = sqlite3_column_int64(g.get(), 2);
    t.last_ns = sqlite3_column_int64(g.get(), 3);
  }
  if (orphans > 0) {
    every_row_readable_ = false;
    // Messages of a skipped (non-CDR) topic are not orphans in the user's eyes, but both are
    // skipped; say how many.
    warnings_.push_back("bag " + path + ": " + std::to_string(orphans) +
                        " messages belong to no readable topic (an unknown topic id or a topic "
                        "that is not CDR); they are skipped");
  }
}

Stmt Sqlite3Source::Prepare(const std::string& sql, const std::string& what) const {
  sqlite3_stmt* raw = nullptr;
  const int rc = sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &raw, nullptr);
  Stmt s(raw);
  if (rc != SQLITE_OK) ThrowSqlite(path_, db_.get(), rc, what);
  return s;
}

bool Sqlite3Source::Step(sqlite3_stmt* s, const std::string& what) const {
  const int rc = sqlite3_step(s);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  ThrowSqlite(path_, db_.get(), rc, what);
}

std::set<std::string> Sqlite3Source::Names(const std::string& sql, int column) const {
  std::set<std::string> names;
  Stmt s = Prepare(sql, "reading the database schema");
  while (Step(s.get(), "reading the database schema")) names.insert(ColumnText(s.get(), column));
  return names;
}

std::string Sqlite3Source::TopicClause(const std::vector<std::size_t>& topics) const {
  if (topics.empty() && every_row_readable_) return {};
  std::string clause = " AND topic_id IN (";
  const std::size_t n = topics.empty() ? ids_.size() : topics.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t index = topics.empty() ? i : topics[i];
    if (index >= ids_.size()) {
      throw Error(ErrorCode::kInvalidInput,
                  "bag " + path_ + ": no topic " + std::to_string(index) + " (it has " +
                      std::to_string(ids_.size()) + ")");
    }
    if (i > 0) clause += ',';
    clause += std::to_string(ids_[index]);
  }
  return clause + ")";
}

void Sqlite3Source::Read(const std::vector<std::size_t>& topics,
                         std::int64_t begin_ns,
                         std::int64_t end_ns,
                         const MessageCallback& f) const {
  const std::string what = "reading the messages";
  Stmt s = Prepare(
      "SELECT topic_id, timestamp, data FROM messages WHERE timestamp BETWEEN ? AND "
      "?" +
          TopicClause(topics) + " ORDER BY timestamp, id",
      what);
  sqlite3_bind_int64(s.get(), 1, begin_ns);
  sqlite3_bind_int64(s.get(), 2, end_ns);
  static const std::uint8_t kEmpty = 0;
  std::size_t delivered = 0;
  while (true) {
    const int rc = sqlite3_step(s.get());
    if (rc == SQLITE_DONE) return;
    if (rc != SQLITE_ROW) {
      ThrowSqlite(path_, db_.get(), rc, what + " (after " + std::to_string(delivered) + ")");
    }
    const auto it = index_.find(sqlite3_column_int64(s.get(), 0));
    if (it == index_.end()) continue;
    StoredMessage m;
    m.topic = it->second;
    m.log_ns = sqlite3_column_int64(s.get(), 1);
    m.publish_ns = m.log_ns;
    const void* blob = sqlite3_column_blob(s.get(), 2);
    m.size = static_cast<std::size_t>(sqlite3_column_bytes(s.get(), 2));
    m.data = blob != nullptr ? static_cast<const std::uint8_t*>(blob) : &kEmpty;
    if (blob == nullptr) m.size = 0;
    ++delivered;
    if (!f(m)) return;
  }
}

std::size_t Sqlite3Source::Count(const std::vector<std::size_t>& topics,
                                 std::int64_t begin_ns,
                                 std::int64_t end_ns) const {
  Stmt s =
      Prepare("SELECT COUNT(*) FROM messages WHERE timestamp BETWEEN ? AND ?" + TopicClause(topics),
              "counting the messages");
  sqlite3_bind_int64(s.get(), 1, begin_ns);
  sqlite3_bind_int64(s.get(), 2, end_ns);
  if (!Step(s.get(), "counting the messages")) return 0;
  return static_cast<std::size_t>(sqlite3_column_int64(s.get(), 0));
}

// ---------------------------------------------------------------------------------------------
// Writer.
// ---------------------------------------------------------------------------------------------

/// The tables of rosbag2's sqlite3 plugin, schema version 4 (Iron, Jazzy, Rolling), column for
/// column, and its timestamp index.
constexpr const char* kSchema[] = {
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);",
    "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
    "metadata TEXT NOT NULL);",
    "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
    "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL,"
    "type_description_hash TEXT NOT NULL);",
    "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,"
    "encoding TEXT NOT NULL,encoded_message_definition TEXT NOT NULL,"
    "type_description_hash TEXT NOT NULL);",
    "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
    "timestamp INTEGER NOT NULL, data BLOB NOT NULL);",
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
    "INSERT INTO schema (schema_version, ros_distro) VALUES (4, '');",
};
constexpr int kMetadataVersion = 5;  // the newest version Humble's rosbag2 parses
constexpr std::size_t kBatchMessages = 2000;
constexpr std::size_t kBatchBytes = 32u << 20;

class Sqlite3Sink final : public MessageSink {
 public:
  Sqlite3Sink(const std::string& path, const SinkOptions& options);
  ~Sqlite3Sink() override;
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
    std::int64_t id = 0;
    std::size_t messages = 0;
    std::int64_t first_ns = 0, last_ns = 0;
  };

  void Exec(const std::string& sql, const std::string& what);
  Stmt Prepare(const std::string& sql, const std::string& what);
  void StepDone(sqlite3_stmt* s, const std::string& what);
  void Commit();

  std::string path_, partial_;
  Db db_;
  Stmt insert_;
  std::vector<Topic> topics_;
  std::set<std::string> defined_types_;
  bool in_transaction_ = false;
  bool finished_ = false;
  std::size_t batch_messages_ = 0, batch_bytes_ = 0;
};

Sqlite3Sink::Sqlite3Sink(const std::string& path, const SinkOptions& options)
    : path_(path), partial_(path + ".partial") {
  if (!options.compression.empty() && options.compression != "none") {
    throw Error(ErrorCode::kInvalidConfig,
                "bag " + path + ": the sqlite3 storage has no compression (asked: '" +
                    options.compression + "'); use none or write MCAP");
  }
  std::error_code ec;
  if (fs::exists(path, ec) || fs::is_symlink(path, ec)) {
    throw Error(ErrorCode::kIo, "bag " + path + ": exists already; limo does not overwrite a bag");
  }
  if (fs::exists(partial_, ec)) {
    throw Error(ErrorCode::kIo,
                "bag " + path + ": " + partial_ +
                    " exists (another write in progress, or a left-over of an interrupted "
                    "one: remove it)");
  }
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(partial_.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  db_.reset(raw);
  try {
    if (rc != SQLITE_OK) ThrowSqlite(path, raw, rc, "cannot create " + partial_);
    // The file is renamed into place only once complete: no journal is needed on disk.
    Exec("PRAGMA journal_mode=MEMORY; PRAGMA synchronous=OFF;", "setting up " + partial_);
    for (const char* sql : kSchema) Exec(sql, "writing the schema to " + partial_);
    insert_ =
        Prepare("INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);", "writing");
  } catch (...) {
    insert_.reset();
    db_.reset();
    fs::remove(partial_, ec);
    throw;
  }
}

Sqlite3Sink::~Sqlite3Sink() {
  if (finished_) return;
  insert_.reset();
  db_.reset();
  std::error_code ec;
  fs::remove(partial_, ec);
}

void Sqlite3Sink::Exec(const std::string& sql, const std::string& what) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_.get(), sql.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    const std::string text = message != nullptr ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    throw Error(CodeOf(rc), "bag " + path_ + ": " + what + ": " + text);
  }
}

Stmt Sqlite3Sink::Prepare(const std::string& sql, const std::string& what) {
  sqlite3_stmt* raw = nullptr;
  const int rc = sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &raw, nullptr);
  Stmt s(raw);
  if (rc != SQLITE_OK) ThrowSqlite(path_, db_.get(), rc, what);
  return s;
}

void Sqlite3Sink::StepDone(sqlite3_stmt* s, const std::string& what) {
  const int rc = sqlite3_step(s);
  sqlite3_reset(s);
  sqlite3_clear_bindings(s);
  if (rc != SQLITE_DONE) ThrowSqlite(path_, db_.get(), rc, what);
}

void Sqlite3Sink::Commit() {
  if (!in_transaction_) return;
  Exec("COMMIT;", "writing " + partial_);
  in_transaction_ = false;
  batch_messages_ = 0;
  batch_bytes_ = 0;
}

std::size_t Sqlite3Sink::AddTopic(const StoredTopic& topic) {
  if (finished_) throw Error(ErrorCode::kInvalidInput, "bag " + path_ + ": finished already");
  if (topic.encoding != MessageEncoding::kCdr) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": topic " + topic.name +
                    " holds ROS 1 messages; a rosbag2 sqlite3 file stores CDR (ROS 2) messages");
  }
  if (topic.name.empty() || topic.type.empty()) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": a topic needs a name and a type (got '" + topic.name + "', '" +
                    topic.type + "')");
  }
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (topics_[i].topic.name != topic.name) continue;
    if (topics_[i].topic.type == topic.type) return i;
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": topic " + topic.name + " declared with two types, " +
                    topics_[i].topic.type + " and " + topic.type);
  }
  const std::string qos = detail::Rosbag2QosProfiles(topic.qos, topic.name);
  Stmt s = Prepare(
      "INSERT INTO topics(name, type, serialization_format, offered_qos_profiles, "
      "type_description_hash) VALUES (?, ?, 'cdr', ?, '')",
      "adding topic " + topic.name);
  sqlite3_bind_text(s.get(), 1, topic.name.data(), static_cast<int>(topic.name.size()), nullptr);
  sqlite3_bind_text(s.get(), 2, topic.type.data(), static_cast<int>(topic.type.size()), nullptr);
  sqlite3_bind_text(s.get(), 3, qos.data(), static_cast<int>(qos.size()), nullptr);
  StepDone(s.get(), "adding topic " + topic.name);
  Topic t;
  t.topic = topic;
  t.topic.qos = qos;
  t.id = sqlite3_last_insert_rowid(db_.get());
  if (!topic.definition.empty() && defined_types_.insert(topic.type).second) {
    Stmt d = Prepare(
        "INSERT INTO message_definitions (topic_type, encoding, encoded_message_definition, "
        "type_description_hash) VALUES (?, 'ros2msg', ?, '')",
        "adding the definition of " + topic.type);
    sqlite3_bind_text(d.get(), 1, topic.type.data(), static_cast<int>(topic.type.size()), nullptr);
    sqlite3_bind_text(
        d.get(), 2, topic.definition.data(), static_cast<int>(topic.definition.size()), nullptr);
    StepDone(d.get(), "adding the definition of " + topic.type);
  }
  topics_.push_back(std::move(t));
  return topics_.size() - 1;
}

void Sqlite3Sink::Write(std::size_t topic,
                        std::int64_t log_ns,
                        std::int64_t /*publish_ns: rosbag2's sqlite3 stores the receive time*/,
                        const std::uint8_t* data,
                        std::size_t size) {
  if (finished_) throw Error(ErrorCode::kInvalidInput, "bag " + path_ + ": finished already");
  if (topic >= topics_.size()) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": no topic " + std::to_string(topic) + " was added");
  }
  if (size > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + path_ + ": a message of " + std::to_string(size) +
                    " bytes is larger than sqlite3 stores (2 GiB)");
  }
  if (!in_transaction_) {
    Exec("BEGIN TRANSACTION;", "writing " + partial_);
    in_transaction_ = true;
  }
  static const std::uint8_t kEmpty = 0;
  sqlite3_bind_int64(insert_.get(), 1, log_ns);
  sqlite3_bind_int64(insert_.get(), 2, topics_[topic].id);
  // A zero-length blob, not NULL: the column is NOT NULL.
  sqlite3_bind_blob(
      insert_.get(), 3, size > 0 ? data : &kEmpty, static_cast<int>(size), SQLITE_STATIC);
  StepDone(insert_.get(), "writing a message to " + partial_);
  Topic& t = topics_[topic];
  if (t.messages == 0 || log_ns < t.first_ns) t.first_ns = log_ns;
  if (t.messages == 0 || log_ns > t.last_ns) t.last_ns = log_ns;
  ++t.messages;
  ++batch_messages_;
  batch_bytes_ += size;
  if (batch_messages_ >= kBatchMessages || batch_bytes_ >= kBatchBytes) Commit();
}

void Sqlite3Sink::Finish() {
  if (finished_) return;
  Commit();
  // The metadata row rosbag2 writes when it closes a file (read back by its reader).
  Rosbag2Metadata m;
  m.version = kMetadataVersion;
  m.storage_identifier = "sqlite3";
  const std::string name = fs::path(path_).filename().string();
  m.relative_file_paths = {name};
  bool any = false;
  std::int64_t first = 0, last = 0;
  for (const Topic& t : topics_) {
    Rosbag2Topic r;
    r.name = t.topic.name;
    r.type = t.topic.type;
    r.offered_qos_profiles = t.topic.qos;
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
  m.files.push_back({name, first, last - first, m.message_count});
  const std::string text = detail::WriteRosbag2MetadataBody(m);
  Stmt s = Prepare("INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?)",
                   "writing the metadata");
  sqlite3_bind_int(s.get(), 1, kMetadataVersion);
  sqlite3_bind_text(s.get(), 2, text.data(), static_cast<int>(text.size()), nullptr);
  StepDone(s.get(), "writing the metadata");
  s.reset();
  insert_.reset();
  const int rc = sqlite3_close(db_.get());
  if (rc != SQLITE_OK) ThrowSqlite(path_, db_.get(), rc, "closing " + partial_);
  db_.release();  // closed
  // On disk before it gets its final name.
  const int fd = ::open(partial_.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw Error(ErrorCode::kIo, "bag " + path_ + ": cannot flush " + partial_ + " to disk");
  }
  ::close(fd);
  std::error_code ec;
  if (fs::exists(path_, ec)) {
    throw Error(ErrorCode::kIo, "bag " + path_ + ": appeared while writing; not overwritten");
  }
  fs::rename(partial_, path_, ec);
  if (ec) {
    throw Error(ErrorCode::kIo,
                "bag " + path_ + ": cannot rename " + partial_ + " to it: " + ec.message());
  }
  finished_ = true;
}

}  // namespace

bool HasSqlite3Magic(const std::uint8_t* bytes, std::size_t size) {
  return size >= 16 && std::memcmp(bytes, "SQLite format 3", 16) == 0;
}

std::unique_ptr<MessageSource> OpenSqlite3(const std::string& path) {
  return std::make_unique<Sqlite3Source>(path);
}

std::unique_ptr<MessageSink> CreateSqlite3(const std::string& path, const SinkOptions& options) {
  return std::make_unique<Sqlite3Sink>(path, options);
}

}  // namespace limo::bag
