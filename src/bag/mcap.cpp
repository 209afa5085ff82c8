// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// MCAP reader and writer, written from the specification (https://mcap.dev/spec) with no MCAP
// library. The reader works on an abstract byte source (a file read with pread, or memory):
// - with a summary (Footer.summary_start != 0 and Chunk Index records in it), opening reads the
//   summary (schemas, channels, chunk indexes, statistics) and a few Message Index records (the
//   exact first and last log time of each channel); no chunk is decompressed;
// - without one (an interrupted recording, a corrupt footer or summary, an unchunked file), it
//   scans the records from the start, decompressing each chunk once to learn the channels and
//   to count the messages; a truncated final record is skipped with a warning.
// Reads decompress one chunk at a time and merge chunks whose time ranges overlap, so messages
// come in log-time order. Chunk CRCs are checked whenever a chunk is decompressed; the data
// section CRC only when the file is scanned (checking it on an indexed 10 GB file would read
// it all at open); the summary CRC at open (a bad summary: a warning, and the file is scanned).
// Count() is exact from the statistics and Message Index records; for a scanned file a window
// that cuts a chunk counts the whole chunk's messages of the topic (an upper bound).
// Messages outside chunks in a file that also has chunk indexes are not read (the
// specification says such files put every message in a chunk). The writer buffers one chunk.

#include <fcntl.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <unordered_map>
#include <utility>

#include "limo/bag/mcap.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : std::uint8_t {
  kOpHeader = 0x01,
  kOpFooter = 0x02,
  kOpSchema = 0x03,
  kOpChannel = 0x04,
  kOpMessage = 0x05,
  kOpChunk = 0x06,
  kOpMessageIndex = 0x07,
  kOpChunkIndex = 0x08,
  kOpStatistics = 0x0B,
  kOpSummaryOffset = 0x0E,
  kOpDataEnd = 0x0F,
};

constexpr std::uint64_t kRecordHeader = 9;  // opcode u8 + length u64
constexpr std::uint64_t kFooterRecord = kRecordHeader + 20;
/// The largest chunk (compressed or not) this reader accepts: rosbag2 writes 768 KiB - 4 MiB.
constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;
/// The largest summary section accepted (a 10 GB bag's summary is a few hundred KiB).
constexpr std::uint64_t kMaxSummaryBytes = 1ull << 30;
/// Message header inside a Message record: channel u16, sequence u32, log and publish time.
constexpr std::uint64_t kMessageHeader = 2 + 4 + 8 + 8;
constexpr std::size_t kNoTopic = std::numeric_limits<std::size_t>::max();

std::string Hex(unsigned v) {
  char b[8];
  std::snprintf(b, sizeof b, "0x%02X", v & 0xFFu);
  return b;
}

/// CRC-32 (the zlib / ISO-HDLC polynomial the specification uses), over any length.
std::uint32_t Crc32(std::uint32_t crc, const std::uint8_t* p, std::size_t n) {
  uLong c = crc;
  while (n > 0) {
    const uInt part = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    c = crc32(c, p, part);
    p += part;
    n -= part;
  }
  return static_cast<std::uint32_t>(c);
}

std::int64_t ToNs(std::uint64_t t) {
  return t > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
             ? std::numeric_limits<std::int64_t>::max()
             : static_cast<std::int64_t>(t);
}

template <class T>
T Load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // MCAP is little-endian, as x86-64 and aarch64 are
  return v;
}

[[noreturn]] void Fail(const std::string& file, const std::string& what) {
  throw Error(ErrorCode::kParse, "mcap " + file + ": " + what);
}

/// Bounds-checked reader of one record's fields.
class Cursor {
 public:
  Cursor(const std::uint8_t* p,
         std::size_t n,
         const std::string& file,
         const char* record,
         std::uint64_t at)
      : p_(p), n_(n), file_(file), record_(record), at_(at) {}

  std::uint8_t U8() { return *Take(1); }
  std::uint16_t U16() { return Load<std::uint16_t>(Take(2)); }
  std::uint32_t U32() { return Load<std::uint32_t>(Take(4)); }
  std::uint64_t U64() { return Load<std::uint64_t>(Take(8)); }
  std::string String() {
    const std::uint32_t n = U32();
    const std::uint8_t* s = Take(n);
    return std::string(reinterpret_cast<const char*>(s), n);
  }
  /// A uint32-length-prefixed field: a view of its bytes.
  std::pair<const std::uint8_t*, std::size_t> Bytes32() {
    const std::uint32_t n = U32();
    return {Take(n), n};
  }
  std::vector<std::pair<std::string, std::string>> StringMap() {
    auto [p, n] = Bytes32();
    Cursor m(p, n, file_, record_, at_);
    std::vector<std::pair<std::string, std::string>> out;
    while (m.remaining() > 0) {
      std::string k = m.String();
      out.emplace_back(std::move(k), m.String());
    }
    return out;
  }
  std::vector<std::pair<std::uint16_t, std::uint64_t>> U16U64Map() {
    auto [p, n] = Bytes32();
    if (n % 10 != 0) Bad("a map of channel ids has " + std::to_string(n) + " bytes, not 10 each");
    std::vector<std::pair<std::uint16_t, std::uint64_t>> out(n / 10);
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i] = {Load<std::uint16_t>(p + 10 * i), Load<std::uint64_t>(p + 10 * i + 2)};
    }
    return out;
  }
  const std::uint8_t* Take(std::size_t n) {
    if (n > n_ - pos_) {
      Bad("truncated (a field needs " + std::to_string(n) + " bytes, " + std::to_string(n_ - pos_) +
          " remain)");
    }
    const std::uint8_t* p = p_ + pos_;
    pos_ += n;
    return p;
  }
  std::size_t remaining() const { return n_ - pos_; }
  [[noreturn]] void Bad(const std::string& what) const {
    Fail(file_,
         std::string("the ") + record_ + " record at byte " + std::to_string(at_) + " is " +
             "corrupt: " + what);
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t pos_ = 0;
  const std::string& file_;
  const char* record_;
  std::uint64_t at_;
};

// ---------------------------------------------------------------------------------------------
// Byte sources.
// ---------------------------------------------------------------------------------------------

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::uint64_t size() const = 0;
  /// Copies [offset, offset + n) into out; the caller has checked the range.
  virtual void ReadAt(std::uint64_t offset, std::size_t n, std::uint8_t* out) const = 0;
};

class MemorySource : public ByteSource {
 public:
  explicit MemorySource(std::vector<std::uint8_t> bytes) : bytes_(std::move(bytes)) {}
  std::uint64_t size() const override { return bytes_.size(); }
  void ReadAt(std::uint64_t offset, std::size_t n, std::uint8_t* out) const override {
    if (n > 0) std::memcpy(out, bytes_.data() + offset, n);
  }

 private:
  std::vector<std::uint8_t> bytes_;
};

class FileSource : public ByteSource {
 public:
  explicit FileSource(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {
      throw Error(ErrorCode::kIo, "mcap " + path + ": cannot open: " + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw Error(ErrorCode::kIo, "mcap " + path + ": not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;
  std::uint64_t size() const override { return size_; }
  void ReadAt(std::uint64_t offset, std::size_t n, std::uint8_t* out) const override {
    while (n > 0) {
      const ssize_t r =
          ::pread(fd_, out, std::min<std::size_t>(n, 1u << 30), static_cast<off_t>(offset));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) {
        throw Error(ErrorCode::kIo,
                    "mcap " + path_ + ": cannot read " + std::to_string(n) + " bytes at byte " +
                        std::to_string(offset) + ": " +
                        (r < 0 ? std::strerror(errno) : "the file shrank"));
      }
      out += r;
      n -= static_cast<std::size_t>(r);
      offset += static_cast<std::uint64_t>(r);
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Decompression.
// ---------------------------------------------------------------------------------------------

void DecompressZstd(const std::string& file,
                    std::uint64_t at,
                    const std::uint8_t* src,
                    std::size_t n,
                    std::vector<std::uint8_t>* out) {
  const unsigned long long declared = ZSTD_getFrameContentSize(src, n);
  if (declared == ZSTD_CONTENTSIZE_ERROR) {
    Fail(file, "the zstd chunk at byte " + std::to_string(at) + " is not a zstd frame");
  }
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared > out->size()) {
    // A first frame larger than the whole chunk claims to be.
    Fail(file,
         "the zstd chunk at byte " + std::to_string(at) + " decompresses to " +
             std::to_string(declared) + " bytes, more than the " + std::to_string(out->size()) +
             " its header declares");
  }
  const std::size_t r = ZSTD_decompress(out->data(), out->size(), src, n);
  if (ZSTD_isError(r)) {
    Fail(file,
         "the zstd chunk at byte " + std::to_string(at) +
             " does not decompress: " + ZSTD_getErrorName(r));
  }
  if (r != out->size()) {
    Fail(file,
         "the zstd chunk at byte " + std::to_string(at) + " decompresses to " + std::to_string(r) +
             " bytes, not the " + std::to_string(out->size()) + " its header declares");
  }
}

void DecompressLz4(const std::string& file,
                   std::uint64_t at,
                   const std::uint8_t* src,
                   std::size_t n,
                   std::vector<std::uint8_t>* out) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
    throw Error(ErrorCode::kIo, "mcap " + file + ": cannot create an LZ4 decompression context");
  }
  std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(
      ctx, &LZ4F_freeDecompressionContext);
  std::size_t in = 0, produced = 0;
  std::size_t hint = 1;
  while (in < n) {
    std::size_t src_size = n - in;
    std::size_t dst_size = out->size() - produced;
    hint = LZ4F_decompress(ctx, out->data() + produced, &dst_size, src + in, &src_size, nullptr);
    if (LZ4F_isError(hint)) {
      Fail(file,
           "the lz4 chunk at byte " + std::to_string(at) +
               " does not decompress: " + LZ4F_getErrorName(hint));
    }
    in += src_size;
    produced += dst_size;
    if (src_size == 0 && dst_size == 0) {
      // No progress: the output is full and the frame wants to write more.
      Fail(file,
           "the lz4 chunk at byte " + std::to_string(at) + " decompresses to more than the " +
               std::to_string(out->size()) + " bytes its header declares");
    }
  }
  if (hint != 0) {
    Fail(file, "the lz4 chunk at byte " + std::to_string(at) + " ends inside an LZ4 frame");
  }
  if (produced != out->size()) {
    Fail(file,
         "the lz4 chunk at byte " + std::to_string(at) + " decompresses to " +
             std::to_string(produced) + " bytes, not the " + std::to_string(out->size()) +
             " its header declares");
  }
}

/// The records of a Chunk record's body (`body`, `n` bytes, the record at byte `at`),
/// decompressed into `out`, their CRC checked.
void DecodeChunk(const std::string& file,
                 std::uint64_t at,
                 const std::uint8_t* body,
                 std::size_t n,
                 std::vector<std::uint8_t>* out) {
  Cursor c(body, n, file, "Chunk", at);
  c.U64();  // message_start_time
  c.U64();  // message_end_time
  const std::uint64_t usize = c.U64();
  const std::uint32_t crc = c.U32();
  const std::string compression = c.String();
  const std::uint64_t csize = c.U64();
  if (csize != c.remaining()) {
    c.Bad("its records field claims " + std::to_string(csize) + " bytes but " +
          std::to_string(c.remaining()) + " remain");
  }
  const std::uint8_t* src = c.Take(static_cast<std::size_t>(csize));
  if (usize > kMaxChunkBytes) {
    c.Bad("it claims " + std::to_string(usize) + " uncompressed bytes, more than this reader " +
          "accepts (" + std::to_string(kMaxChunkBytes) + ")");
  }
  if (compression.empty()) {
    if (usize != csize) {
      c.Bad("uncompressed, but its sizes differ (" + std::to_string(usize) + " and " +
            std::to_string(csize) + ")");
    }
    out->assign(src, src + csize);
  } else if (compression == "zstd" || compression == "lz4") {
    // zstd's densest blocks (RLE) give 128 KiB per 4 bytes, LZ4's about 255 bytes per byte.
    const std::uint64_t ratio = compression == "zstd" ? 32768 : 256;
    if (usize > csize * ratio + 4096) {
      c.Bad("it claims " + std::to_string(usize) + " bytes from " + std::to_string(csize) +
            " compressed ones, more than " + compression + " can give");
    }
    out->resize(static_cast<std::size_t>(usize));
    if (compression == "zstd") {
      DecompressZstd(file, at, src, static_cast<std::size_t>(csize), out);
    } else {
      DecompressLz4(file, at, src, static_cast<std::size_t>(csize), out);
    }
  } else {
    Fail(file,
         "the chunk at byte " + std::to_string(at) + " is compressed with \"" + compression +
             "\", which this reader does not support (zstd, lz4 or none)");
  }
  if (crc != 0) {
    const std::uint32_t got = Crc32(0, out->data(), out->size());
    if (got != crc) {
      Fail(file,
           "CRC mismatch in the chunk at byte " + std::to_string(at) +
               ": the file is corrupt (stored " + std::to_string(crc) + ", computed " +
               std::to_string(got) + ")");
    }
  }
}

/// Calls f(opcode, body, length, offset) for each record of a decompressed chunk.
template <class F>
void ForEachChunkRecord(const std::string& file,
                        std::uint64_t chunk_at,
                        const std::vector<std::uint8_t>& records,
                        F&& f) {
  std::size_t pos = 0;
  const std::size_t n = records.size();
  while (pos < n) {
    if (n - pos < kRecordHeader) {
      Fail(file,
           "the chunk at byte " + std::to_string(chunk_at) +
               " ends inside a record header (at offset " + std::to_string(pos) + ")");
    }
    const std::uint8_t op = records[pos];
    const std::uint64_t len = Load<std::uint64_t>(records.data() + pos + 1);
    if (len > n - pos - kRecordHeader) {
      Fail(file,
           "a record (opcode " + Hex(op) + ") at offset " + std::to_string(pos) +
               " of the chunk at byte " + std::to_string(chunk_at) + " claims " +
               std::to_string(len) + " bytes, more than the chunk holds");
    }
    f(op, records.data() + pos + kRecordHeader, static_cast<std::size_t>(len), pos);
    pos += kRecordHeader + static_cast<std::size_t>(len);
  }
}

// ---------------------------------------------------------------------------------------------
// The reader.
// ---------------------------------------------------------------------------------------------

struct Schema {
  std::string name, encoding, data;
};

struct ChannelInfo {
  std::size_t topic = kNoTopic;  ///< kNoTopic: skipped (an encoding that is neither cdr nor ros1)
};

struct ChunkInfo {
  std::uint64_t start = 0, end = 0;  ///< message log times
  std::uint64_t offset = 0;          ///< of the Chunk record
  std::uint64_t length = 0;          ///< of the Chunk record, opcode and length included
  std::vector<std::pair<std::uint16_t, std::uint64_t>> index;   ///< channel -> Message Index
  std::vector<std::pair<std::uint16_t, std::uint64_t>> counts;  ///< channel -> messages
  bool counted = false;  ///< `counts` known (the chunk was decompressed at open)
  bool Has(std::uint16_t ch) const {
    const auto& v = counted ? counts : index;
    return std::any_of(v.begin(), v.end(), [&](const auto& e) { return e.first == ch; });
  }
};

/// A Message record directly in the data section.
struct LooseMessage {
  std::uint64_t log_time = 0, offset = 0, length = 0;
  std::uint16_t channel = 0;
};

struct ChannelTally {
  std::uint64_t count = 0, first = 0, last = 0;
  void Add(std::uint64_t t) {
    if (count == 0 || t < first) first = t;
    if (count == 0 || t > last) last = t;
    ++count;
  }
};

/// One message of a read, located in a decompressed chunk or in the file.
struct Entry {
  std::uint64_t log_time = 0, publish_time = 0;
  std::uint64_t major = 0, minor = 0;  ///< file order: chunk offset and offset inside it
  std::size_t data = 0, size = 0;      ///< in the chunk's records, or the record's file range
  std::size_t topic = 0;
};

/// A source of messages in a merge: one decompressed chunk, or the loose messages.
struct Stream {
  std::vector<std::uint8_t> records;
  std::vector<Entry> entries;
  std::size_t next = 0;
  bool loose = false;
};

class McapReader : public MessageSource {
 public:
  McapReader(std::string name, std::unique_ptr<ByteSource> src)
      : name_(std::move(name)), src_(std::move(src)) {
    Open();
  }

  StorageFormat format() const override { return StorageFormat::kMcap; }
  const std::string& path() const override { return name_; }
  std::uint64_t file_bytes() const override { return src_->size(); }
  const std::vector<StoredTopic>& topics() const override { return topics_; }
  std::vector<std::string> warnings() const override {
    std::lock_guard<std::mutex> lock(warnings_mutex_);
    return warnings_;
  }

  void Read(const std::vector<std::size_t>& topics,
            std::int64_t begin_ns,
            std::int64_t end_ns,
            const MessageCallback& f) const override;
  std::size_t Count(const std::vector<std::size_t>& topics,
                    std::int64_t begin_ns,
                    std::int64_t end_ns) const override;

 private:
  void Open();
  bool LoadSummary(std::uint64_t summary_start,
                   std::uint64_t summary_offset_start,
                   std::uint32_t summary_crc,
                   std::uint64_t footer_at);
  void Scan();
  /// Decompresses every chunk once: its channels, message counts and times.
  void TallyChunks();
  void TallyChunk(ChunkInfo* c, std::vector<std::uint8_t>* raw, std::vector<std::uint8_t>* records);
  void IndexTimes();
  void Warn(std::string w) const {
    std::lock_guard<std::mutex> lock(warnings_mutex_);
    warnings_.push_back(std::move(w));
  }

  std::vector<std::uint8_t> ReadRange(std::uint64_t at, std::uint64_t n) const {
    if (at > src_->size() || n > src_->size() - at) {
      Fail(name_,
           std::to_string(n) + " bytes at byte " + std::to_string(at) +
               " lie beyond the end of the file (" + std::to_string(src_->size()) + " bytes)");
    }
    std::vector<std::uint8_t> v(static_cast<std::size_t>(n));
    src_->ReadAt(at, v.size(), v.data());
    return v;
  }
  void AddSchema(const std::uint8_t* body, std::size_t n, std::uint64_t at);
  void AddChannel(const std::uint8_t* body, std::size_t n, std::uint64_t at);
  /// The channel of a message, or a kParse error when the file never declared it.
  const ChannelInfo& ChannelOf(std::uint16_t id, std::uint64_t at) const {
    auto it = channels_.find(id);
    if (it == channels_.end()) {
      Fail(name_,
           "a message at byte " + std::to_string(at) + " is on channel id " + std::to_string(id) +
               ", which the file never declares");
    }
    return it->second;
  }
  /// Reads and decompresses the chunk; `records` gets its records.
  /// Reads the chunk record into `raw` and decompresses it into `records` (both reused, so
  /// that a read does not allocate and clear fresh pages for every chunk).
  void LoadChunk(const ChunkInfo& c,
                 std::vector<std::uint8_t>* raw,
                 std::vector<std::uint8_t>* records) const;
  /// The log times of `channel` in a chunk's Message Index record.
  std::vector<std::uint64_t> IndexTimesOf(const ChunkInfo& c, std::uint16_t channel) const;
  std::vector<std::uint16_t> WantedChannels(const std::vector<std::size_t>& topics) const;

  std::string name_;
  std::unique_ptr<ByteSource> src_;
  std::uint64_t header_end_ = 0;
  std::vector<StoredTopic> topics_;
  std::vector<std::uint16_t> topic_channel_;  ///< topic index -> channel id
  std::unordered_map<std::uint16_t, Schema> schemas_;
  std::unordered_map<std::uint16_t, ChannelInfo> channels_;
  std::vector<ChunkInfo> chunks_;
  std::vector<LooseMessage> loose_;
  std::unordered_map<std::uint16_t, ChannelTally> tally_;
  mutable std::mutex warnings_mutex_;
  mutable std::vector<std::string> warnings_;
  mutable std::mutex buffers_mutex_;
  mutable std::vector<std::vector<std::uint8_t>> spare_;  ///< chunk buffers between reads
};

void McapReader::AddSchema(const std::uint8_t* body, std::size_t n, std::uint64_t at) {
  Cursor c(body, n, name_, "Schema", at);
  const std::uint16_t id = c.U16();
  Schema s;
  s.name = c.String();
  s.encoding = c.String();
  auto [p, len] = c.Bytes32();
  s.data.assign(reinterpret_cast<const char*>(p), len);
  if (id == 0) return;  // invalid by the specification: ignored
  schemas_.emplace(id, std::move(s));
}

void McapReader::AddChannel(const std::uint8_t* body, std::size_t n, std::uint64_t at) {
  Cursor c(body, n, name_, "Channel", at);
  const std::uint16_t id = c.U16();
  const std::uint16_t schema_id = c.U16();
  std::string topic = c.String();
  std::string encoding = c.String();
  auto metadata = c.StringMap();
  if (channels_.count(id) != 0) return;  // a repeat (the summary's copy, a later chunk)
  const Schema* schema = nullptr;
  if (schema_id != 0) {
    auto it = schemas_.find(schema_id);
    if (it == schemas_.end()) {
      Fail(name_,
           "channel " + std::to_string(id) + " (" + topic + ") at byte " + std::to_string(at) +
               " refers to schema " + std::to_string(schema_id) +
               ", which the file does not declare before it");
    }
    schema = &it->second;
  }
  ChannelInfo info;
  MessageEncoding enc;
  if (encoding == "cdr") {
    enc = MessageEncoding::kCdr;
  } else if (encoding == "ros1") {
    enc = MessageEncoding::kRos1;
  } else {
    Warn("topic " + topic + " is skipped: its message encoding \"" + encoding +
         "\" is neither cdr (ROS 2) nor ros1");
    channels_.emplace(id, info);
    return;
  }
  StoredTopic t;
  t.name = std::move(topic);
  t.encoding = enc;
  if (schema != nullptr) {
    t.type = schema->name;
    t.definition = schema->data;
  }
  for (const auto& [k, v] : metadata) {
    if (k == "offered_qos_profiles") t.qos = v;
    if (k == "md5sum") t.md5sum = v;
  }
  info.topic = topics_.size();
  topics_.push_back(std::move(t));
  topic_channel_.push_back(id);
  channels_.emplace(id, info);
}

void McapReader::Open() {
  const std::uint64_t size = src_->size();
  if (size < sizeof kMagic + kRecordHeader) {
    Fail(name_, "too short to be an MCAP file (" + std::to_string(size) + " bytes)");
  }
  std::uint8_t head[sizeof kMagic + kRecordHeader];
  src_->ReadAt(0, sizeof head, head);
  if (!HasMcapMagic(head, sizeof head)) Fail(name_, "not an MCAP file (wrong magic)");
  const std::uint64_t header_len = Load<std::uint64_t>(head + 9);
  if (head[8] != kOpHeader) {
    Fail(name_, "the first record is not a Header (opcode " + Hex(head[8]) + ")");
  }
  if (header_len > size - sizeof head) Fail(name_, "the Header record is truncated");
  {
    const auto body = ReadRange(sizeof head, header_len);
    Cursor c(body.data(), body.size(), name_, "Header", sizeof kMagic);
    c.String();  // profile: "ros2" from rosbag2, "ros1", or anything else; the channels decide
    c.String();  // library
  }
  header_end_ = sizeof head + header_len;

  // The footer and closing magic.
  bool summary = false;
  if (size >= header_end_ + kFooterRecord + sizeof kMagic) {
    std::uint8_t tail[kFooterRecord + sizeof kMagic];
    const std::uint64_t footer_at = size - sizeof tail;
    src_->ReadAt(footer_at, sizeof tail, tail);
    if (std::memcmp(tail + kFooterRecord, kMagic, sizeof kMagic) == 0 && tail[0] == kOpFooter &&
        Load<std::uint64_t>(tail + 1) == 20) {
      const std::uint64_t summary_start = Load<std::uint64_t>(tail + 9);
      const std::uint64_t summary_offset_start = Load<std::uint64_t>(tail + 17);
      const std::uint32_t summary_crc = Load<std::uint32_t>(tail + 25);
      auto reset = [this] {
        schemas_.clear();
        channels_.clear();
        topics_.clear();
        topic_channel_.clear();
        chunks_.clear();
        tally_.clear();
        warnings_.clear();  // the notes on skipped channels come again from the scan
      };
      if (summary_start == 0) {
        Warn("the file has no summary: it was read by scanning its records");
      } else {
        try {
          summary = LoadSummary(summary_start, summary_offset_start, summary_crc, footer_at);
          if (!summary) reset();
        } catch (const Error& e) {
          if (e.code() != ErrorCode::kParse) throw;
          reset();
          Warn(std::string("the summary is unusable (") + e.what() +
               "); the file was read by scanning its records");
        }
      }
    } else {
      Warn(
          "the file has no footer (an interrupted recording?): it was read by scanning its "
          "records");
    }
  } else {
    Warn(
        "the file has no footer (an interrupted recording?): it was read by scanning its "
        "records");
  }
  if (!summary) Scan();
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    auto it = tally_.find(topic_channel_[i]);
    if (it == tally_.end()) continue;
    topics_[i].messages = static_cast<std::size_t>(it->second.count);
    topics_[i].first_ns = ToNs(it->second.first);
    topics_[i].last_ns = ToNs(it->second.last);
  }
}

bool McapReader::LoadSummary(std::uint64_t summary_start,
                             std::uint64_t summary_offset_start,
                             std::uint32_t summary_crc,
                             std::uint64_t footer_at) {
  if (summary_start < header_end_ || summary_start > footer_at) {
    Fail(
        name_,
        "the footer's summary_start (" + std::to_string(summary_start) + ") lies outside the file");
  }
  if (summary_offset_start != 0 &&
      (summary_offset_start < summary_start || summary_offset_start > footer_at)) {
    Fail(name_,
         "the footer's summary_offset_start (" + std::to_string(summary_offset_start) +
             ") lies outside the summary");
  }
  const std::uint64_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_at;
  if (footer_at - summary_start > kMaxSummaryBytes) {
    Fail(name_,
         "the summary claims " + std::to_string(footer_at - summary_start) +
             " bytes, more than this reader accepts");
  }
  // The CRC covers the summary, the summary offsets and the footer up to summary_crc.
  const auto bytes = ReadRange(summary_start, footer_at - summary_start + kRecordHeader + 16);
  if (summary_crc != 0) {
    const std::uint32_t got = Crc32(0, bytes.data(), bytes.size());
    if (got != summary_crc) Fail(name_, "CRC mismatch in the summary section");
  }
  bool have_stats = false;
  std::uint64_t stats_messages = 0;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> stats_counts;
  const std::size_t n = static_cast<std::size_t>(summary_end - summary_start);
  std::size_t pos = 0;
  while (pos < n) {
    const std::uint64_t at = summary_start + pos;
    if (n - pos < kRecordHeader) Fail(name_, "the summary ends inside a record header");
    const std::uint8_t op = bytes[pos];
    const std::uint64_t len = Load<std::uint64_t>(bytes.data() + pos + 1);
    if (len > n - pos - kRecordHeader) {
      Fail(name_,
           "a summary record (opcode " + Hex(op) + ") at byte " + std::to_string(at) +
               " runs past the end of the summary");
    }
    const std::uint8_t* body = bytes.data() + pos + kRecordHeader;
    const std::size_t blen = static_cast<std::size_t>(len);
    if (op == kOpSchema) {
      AddSchema(body, blen, at);
    } else if (op == kOpChannel) {
      AddChannel(body, blen, at);
    } else if (op == kOpStatistics) {
      Cursor c(body, blen, name_, "Statistics", at);
      stats_messages = c.U64();
      c.U16();
      c.U32();
      c.U32();
      c.U32();
      c.U32();
      c.U64();
      c.U64();
      stats_counts = c.U16U64Map();
      have_stats = true;
    } else if (op == kOpChunkIndex) {
      Cursor c(body, blen, name_, "Chunk Index", at);
      ChunkInfo ci;
      ci.start = c.U64();
      ci.end = c.U64();
      ci.offset = c.U64();
      ci.length = c.U64();
      ci.index = c.U16U64Map();
      const std::uint64_t index_length = c.U64();
      c.String();  // compression, checked when the chunk is read
      c.U64();
      c.U64();
      if (ci.offset < header_end_ || ci.offset > summary_start ||
          ci.length > summary_start - ci.offset || ci.length < kRecordHeader + 36) {
        c.Bad("it places its chunk (" + std::to_string(ci.length) + " bytes at byte " +
              std::to_string(ci.offset) + ") outside the data section");
      }
      if (ci.length > kMaxChunkBytes + 4096) {
        c.Bad("its chunk has " + std::to_string(ci.length) + " bytes, more than this reader " +
              "accepts");
      }
      const std::uint64_t index_at = ci.offset + ci.length;
      for (const auto& [ch, off] : ci.index) {
        if (off < index_at || off > summary_start || summary_start - off < kRecordHeader + 6 ||
            off - index_at > index_length) {
          c.Bad("the message index of channel " + std::to_string(ch) + " is not after its chunk");
        }
      }
      chunks_.push_back(std::move(ci));
    }
    pos += kRecordHeader + blen;
  }
  if (chunks_.empty() && !(have_stats && stats_messages == 0)) {
    // No chunk indexes: an unchunked file (messages in the data section) or one whose writer
    // left them out. Scanning finds everything.
    return false;
  }
  const bool indexed = std::all_of(chunks_.begin(), chunks_.end(), [](const ChunkInfo& c) {
    return !c.index.empty() || (c.start == 0 && c.end == 0);
  });
  if (!indexed) {
    Warn(
        "the file has chunks without message indexes: every chunk was read to count the "
        "messages");
    TallyChunks();
    return true;
  }
  if (have_stats && !stats_counts.empty()) {
    for (const auto& [ch, count] : stats_counts) tally_[ch].count = count;
  } else {
    for (const ChunkInfo& c : chunks_) {
      for (const auto& e : c.index) tally_[e.first].count += IndexTimesOf(c, e.first).size();
    }
  }
  IndexTimes();
  return true;
}

std::vector<std::uint64_t> McapReader::IndexTimesOf(const ChunkInfo& c,
                                                    std::uint16_t channel) const {
  std::uint64_t at = 0;
  for (const auto& e : c.index) {
    if (e.first == channel) at = e.second;
  }
  std::uint8_t h[kRecordHeader];
  if (at == 0 || at > src_->size() || src_->size() - at < kRecordHeader) {
    Fail(name_,
         "the message index of channel " + std::to_string(channel) + " at byte " +
             std::to_string(at) + " lies outside the file");
  }
  src_->ReadAt(at, sizeof h, h);
  const std::uint64_t len = Load<std::uint64_t>(h + 1);
  if (h[0] != kOpMessageIndex || len > kMaxChunkBytes) {
    Fail(name_,
         "the Chunk Index of the chunk at byte " + std::to_string(c.offset) +
             " points to a record that is not a Message Index (byte " + std::to_string(at) + ")");
  }
  const auto body = ReadRange(at + kRecordHeader, len);
  Cursor r(body.data(), body.size(), name_, "Message Index", at);
  if (r.U16() != channel) r.Bad("it is for another channel than its Chunk Index says");
  auto [p, n] = r.Bytes32();
  if (n % 16 != 0) r.Bad("its entries are not 16 bytes each");
  std::vector<std::uint64_t> times(n / 16);
  for (std::size_t i = 0; i < times.size(); ++i) times[i] = Load<std::uint64_t>(p + 16 * i);
  return times;
}

void McapReader::IndexTimes() {
  // The exact first and last log time of each channel from the Message Index records of the
  // chunks that can hold them: by chunk start time until no later chunk can be earlier (and
  // the mirror for the last), which usually reads one or two small records per channel.
  std::vector<const ChunkInfo*> by_start, by_end;
  for (const ChunkInfo& c : chunks_) {
    by_start.push_back(&c);
    by_end.push_back(&c);
  }
  std::stable_sort(by_start.begin(), by_start.end(), [](const ChunkInfo* a, const ChunkInfo* b) {
    return a->start < b->start;
  });
  std::stable_sort(by_end.begin(), by_end.end(), [](const ChunkInfo* a, const ChunkInfo* b) {
    return a->end > b->end;
  });
  for (auto& [ch, t] : tally_) {
    if (t.count == 0) continue;
    bool have = false;
    for (const ChunkInfo* c : by_start) {
      if (have && c->start >= t.first) break;
      if (!c->Has(ch)) continue;
      for (std::uint64_t v : IndexTimesOf(*c, ch)) {
        if (!have || v < t.first) t.first = v;
        have = true;
      }
    }
    have = false;
    for (const ChunkInfo* c : by_end) {
      if (have && c->end <= t.last) break;
      if (!c->Has(ch)) continue;
      for (std::uint64_t v : IndexTimesOf(*c, ch)) {
        if (!have || v > t.last) t.last = v;
        have = true;
      }
    }
  }
}

void McapReader::LoadChunk(const ChunkInfo& c,
                           std::vector<std::uint8_t>* raw,
                           std::vector<std::uint8_t>* records) const {
  if (c.offset > src_->size() || c.length > src_->size() - c.offset) {
    Fail(name_, "the chunk at byte " + std::to_string(c.offset) + " runs past the end of the file");
  }
  std::vector<std::uint8_t>& rec = *raw;
  rec.resize(static_cast<std::size_t>(c.length));
  src_->ReadAt(c.offset, rec.size(), rec.data());
  if (rec[0] != kOpChunk || Load<std::uint64_t>(rec.data() + 1) != c.length - kRecordHeader) {
    Fail(name_,
         "the Chunk Index points to byte " + std::to_string(c.offset) +
             ", which is not a chunk of the length it says");
  }
  DecodeChunk(name_, c.offset, rec.data() + kRecordHeader, rec.size() - kRecordHeader, records);
}

void McapReader::TallyChunks() {
  std::vector<std::uint8_t> raw, records;
  for (ChunkInfo& c : chunks_) TallyChunk(&c, &raw, &records);
}

void McapReader::TallyChunk(ChunkInfo* chunk,
                            std::vector<std::uint8_t>* raw,
                            std::vector<std::uint8_t>* buffer) {
  ChunkInfo& c = *chunk;
  std::vector<std::uint8_t>& records = *buffer;
  {
    LoadChunk(c, raw, &records);
    std::map<std::uint16_t, std::uint64_t> counts;
    bool any = false;
    ForEachChunkRecord(
        name_,
        c.offset,
        records,
        [&](std::uint8_t op, const std::uint8_t* body, std::size_t n, std::size_t pos) {
          if (op == kOpSchema) {
            AddSchema(body, n, c.offset);
          } else if (op == kOpChannel) {
            AddChannel(body, n, c.offset);
          } else if (op == kOpMessage) {
            Cursor m(body, n, name_, "Message", c.offset + pos);
            const std::uint16_t ch = m.U16();
            m.U32();
            const std::uint64_t t = m.U64();
            m.U64();
            ChannelOf(ch, c.offset);
            tally_[ch].Add(t);
            ++counts[ch];
            if (!any || t < c.start) c.start = t;
            if (!any || t > c.end) c.end = t;
            any = true;
          }
        });
    c.counts.assign(counts.begin(), counts.end());
    c.counted = true;
  }
}

void McapReader::Scan() {
  const std::uint64_t size = src_->size();
  std::uint64_t pos = header_end_;
  std::vector<std::uint8_t> raw, records;
  std::size_t complete_chunks = 0;
  while (true) {
    if (pos == size) {
      Warn("the file ends at byte " + std::to_string(pos) + " without a Data End record");
      break;
    }
    if (size - pos < kRecordHeader) {
      Warn("the file ends inside a record header at byte " + std::to_string(pos) +
           "; the records before it were read");
      break;
    }
    std::uint8_t h[kRecordHeader];
    src_->ReadAt(pos, sizeof h, h);
    const std::uint8_t op = h[0];
    const std::uint64_t len = Load<std::uint64_t>(h + 1);
    if (len > size - pos - kRecordHeader) {
      if (op == kOpChunk) {
        Warn("the file ends inside a chunk at byte " + std::to_string(pos) + "; read the " +
             std::to_string(complete_chunks) + " complete chunks");
      } else {
        Warn("the file ends inside a record (opcode " + Hex(op) + ") at byte " +
             std::to_string(pos) + "; the records before it were read");
      }
      break;
    }
    const std::uint64_t body_at = pos + kRecordHeader;
    bool done = false;
    switch (op) {
      case kOpSchema:
        AddSchema(ReadRange(body_at, len).data(), static_cast<std::size_t>(len), pos);
        break;
      case kOpChannel: {
        const auto body = ReadRange(body_at, len);
        AddChannel(body.data(), body.size(), pos);
        break;
      }
      case kOpMessage: {
        std::uint8_t m[kMessageHeader];
        if (len < kMessageHeader) {
          Fail(name_, "the Message record at byte " + std::to_string(pos) + " is truncated");
        }
        src_->ReadAt(body_at, sizeof m, m);
        LooseMessage lm;
        lm.channel = Load<std::uint16_t>(m);
        lm.log_time = Load<std::uint64_t>(m + 6);
        lm.offset = pos;
        lm.length = len;
        ChannelOf(lm.channel, pos);
        tally_[lm.channel].Add(lm.log_time);
        loose_.push_back(lm);
        break;
      }
      case kOpChunk: {
        if (len > kMaxChunkBytes + 4096) {
          Fail(name_,
               "the chunk at byte " + std::to_string(pos) + " has " + std::to_string(len) +
                   " bytes, more than this reader accepts");
        }
        if (len < 36)
          Fail(name_, "the Chunk record at byte " + std::to_string(pos) + " is truncated");
        ChunkInfo c;
        c.offset = pos;
        c.length = kRecordHeader + len;
        TallyChunk(&c, &raw, &records);  // in file order: its channels serve the records after it
        chunks_.push_back(std::move(c));
        ++complete_chunks;
        break;
      }
      case kOpDataEnd: {
        std::uint8_t b[4];
        if (len < 4)
          Fail(name_, "the Data End record at byte " + std::to_string(pos) + " is truncated");
        src_->ReadAt(body_at, 4, b);
        const std::uint32_t crc = Load<std::uint32_t>(b);
        if (crc != 0) {
          // The whole data section is read anyway when scanning: check its CRC.
          std::uint32_t got = 0;
          std::vector<std::uint8_t> block(std::min<std::uint64_t>(pos, 4u << 20));
          for (std::uint64_t at = 0; at < pos;) {
            const std::size_t k =
                static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), pos - at));
            src_->ReadAt(at, k, block.data());
            got = Crc32(got, block.data(), k);
            at += k;
          }
          if (got != crc) Fail(name_, "CRC mismatch in the data section: the file is corrupt");
        }
        done = true;
        break;
      }
      case kOpFooter:
        done = true;
        break;
      default:
        break;  // message indexes, attachments, metadata, unknown and private records
    }
    if (done) break;
    pos += kRecordHeader + len;
  }
}

std::vector<std::uint16_t> McapReader::WantedChannels(
    const std::vector<std::size_t>& topics) const {
  std::vector<std::uint16_t> out;
  if (topics.empty()) return topic_channel_;
  for (std::size_t t : topics) {
    if (t >= topics_.size()) {
      throw Error(ErrorCode::kInvalidInput,
                  "mcap " + name_ + ": no topic " + std::to_string(t) + " (the file has " +
                      std::to_string(topics_.size()) + ")");
    }
    out.push_back(topic_channel_[t]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

void McapReader::Read(const std::vector<std::size_t>& topics,
                      std::int64_t begin_ns,
                      std::int64_t end_ns,
                      const MessageCallback& f) const {
  const std::vector<std::uint16_t> wanted = WantedChannels(topics);
  if (end_ns < 0 || begin_ns > end_ns || wanted.empty()) return;
  const std::uint64_t begin = begin_ns < 0 ? 0 : static_cast<std::uint64_t>(begin_ns);
  const std::uint64_t end = static_cast<std::uint64_t>(end_ns);
  auto is_wanted = [&](std::uint16_t ch) {
    return std::binary_search(wanted.begin(), wanted.end(), ch);
  };

  std::vector<const ChunkInfo*> selected;
  for (const ChunkInfo& c : chunks_) {
    if (c.end < begin || c.start > end) continue;
    if (std::none_of(wanted.begin(), wanted.end(), [&](std::uint16_t ch) { return c.Has(ch); })) {
      continue;
    }
    selected.push_back(&c);
  }
  std::stable_sort(selected.begin(), selected.end(), [](const ChunkInfo* a, const ChunkInfo* b) {
    return a->start < b->start;
  });

  // A min-heap of streams on their next message (log time, then file order).
  auto later = [](const std::unique_ptr<Stream>& a, const std::unique_ptr<Stream>& b) {
    const Entry& x = a->entries[a->next];
    const Entry& y = b->entries[b->next];
    if (x.log_time != y.log_time) return x.log_time > y.log_time;
    if (x.major != y.major) return x.major > y.major;
    return x.minor > y.minor;
  };
  std::vector<std::unique_ptr<Stream>> heap;
  {
    auto s = std::make_unique<Stream>();
    s->loose = true;
    for (const LooseMessage& m : loose_) {
      if (m.log_time < begin || m.log_time > end || !is_wanted(m.channel)) continue;
      Entry e;
      e.log_time = m.log_time;
      e.major = m.offset;
      e.data = static_cast<std::size_t>(m.offset);
      e.size = static_cast<std::size_t>(m.length);
      e.topic = channels_.at(m.channel).topic;
      s->entries.push_back(e);
    }
    std::stable_sort(s->entries.begin(), s->entries.end(), [](const Entry& a, const Entry& b) {
      return a.log_time < b.log_time;
    });
    if (!s->entries.empty()) heap.push_back(std::move(s));
  }
  // The buffers of finished chunks, reused within the read and kept for the next one: fresh
  // pages for every chunk cost more than decompressing it (measured: 2-3x on a 4 MiB chunk).
  struct Buffers {
    const McapReader* self;
    std::vector<std::vector<std::uint8_t>> pool;
    std::vector<std::uint8_t> raw;
    explicit Buffers(const McapReader* r) : self(r) {
      std::lock_guard<std::mutex> lock(self->buffers_mutex_);
      pool.swap(self->spare_);
      if (!pool.empty()) {
        raw = std::move(pool.back());
        pool.pop_back();
      }
    }
    ~Buffers() {
      pool.push_back(std::move(raw));
      if (pool.size() > 3) pool.resize(3);
      std::lock_guard<std::mutex> lock(self->buffers_mutex_);
      if (self->spare_.empty()) self->spare_.swap(pool);
    }
  } buffers(this);
  std::vector<std::vector<std::uint8_t>>& pool = buffers.pool;
  std::vector<std::uint8_t>& raw = buffers.raw;
  std::vector<std::uint8_t> scratch;
  std::size_t next_chunk = 0;
  while (true) {
    if (next_chunk < selected.size() &&
        (heap.empty() ||
         selected[next_chunk]->start <= heap.front()->entries[heap.front()->next].log_time)) {
      const ChunkInfo& c = *selected[next_chunk++];
      auto s = std::make_unique<Stream>();
      if (!pool.empty()) {
        s->records = std::move(pool.back());
        pool.pop_back();
      }
      LoadChunk(c, &raw, &s->records);
      ForEachChunkRecord(
          name_,
          c.offset,
          s->records,
          [&](std::uint8_t op, const std::uint8_t* body, std::size_t n, std::size_t pos) {
            if (op != kOpMessage) return;
            Cursor m(body, n, name_, "Message", c.offset + pos);
            const std::uint16_t ch = m.U16();
            m.U32();
            Entry e;
            e.log_time = m.U64();
            e.publish_time = m.U64();
            const ChannelInfo& info = ChannelOf(ch, c.offset);
            if (info.topic == kNoTopic || !is_wanted(ch) || e.log_time < begin ||
                e.log_time > end) {
              return;
            }
            if (e.log_time < c.start) {
              // The merge relies on the start times: a chunk that starts earlier than its
              // index says would come out of order.
              Fail(name_,
                   "the chunk at byte " + std::to_string(c.offset) + " holds a message at " +
                       std::to_string(e.log_time) + " ns, before the start time its index gives (" +
                       std::to_string(c.start) + "): the index is corrupt");
            }
            e.major = c.offset;
            e.minor = pos;
            e.data = pos + kRecordHeader + kMessageHeader;
            e.size = n - kMessageHeader;
            e.topic = info.topic;
            s->entries.push_back(e);
          });
      std::stable_sort(s->entries.begin(), s->entries.end(), [](const Entry& a, const Entry& b) {
        return a.log_time < b.log_time;
      });
      if (!s->entries.empty()) {
        heap.push_back(std::move(s));
        std::push_heap(heap.begin(), heap.end(), later);
      } else {
        pool.push_back(std::move(s->records));
      }
      continue;
    }
    if (heap.empty()) break;
    std::pop_heap(heap.begin(), heap.end(), later);
    Stream& s = *heap.back();
    const Entry& e = s.entries[s.next];
    StoredMessage msg;
    msg.topic = e.topic;
    msg.log_ns = ToNs(e.log_time);
    if (s.loose) {
      scratch.resize(e.size);
      src_->ReadAt(e.data + kRecordHeader, e.size, scratch.data());
      msg.publish_ns = ToNs(Load<std::uint64_t>(scratch.data() + 14));
      msg.data = scratch.data() + kMessageHeader;
      msg.size = e.size - kMessageHeader;
    } else {
      msg.publish_ns = ToNs(e.publish_time);
      msg.data = s.records.data() + e.data;
      msg.size = e.size;
    }
    if (++s.next == s.entries.size()) {
      // `msg` points into the stream: keep it alive through the callback.
      const std::unique_ptr<Stream> done = std::move(heap.back());
      heap.pop_back();
      if (!f(msg)) return;
      if (!done->loose) pool.push_back(std::move(done->records));
    } else {
      const bool go = f(msg);
      std::push_heap(heap.begin(), heap.end(), later);
      if (!go) return;
    }
  }
}

std::size_t McapReader::Count(const std::vector<std::size_t>& topics,
                              std::int64_t begin_ns,
                              std::int64_t end_ns) const {
  const std::vector<std::uint16_t> wanted = WantedChannels(topics);
  if (end_ns < 0 || begin_ns > end_ns) return 0;
  const std::uint64_t begin = begin_ns < 0 ? 0 : static_cast<std::uint64_t>(begin_ns);
  const std::uint64_t end = static_cast<std::uint64_t>(end_ns);
  std::uint64_t total = 0;
  std::vector<std::uint16_t> partial;  // channels the window cuts
  for (std::uint16_t ch : wanted) {
    auto it = tally_.find(ch);
    if (it == tally_.end() || it->second.count == 0) continue;
    if (begin <= it->second.first && end >= it->second.last) {
      total += it->second.count;
    } else {
      partial.push_back(ch);
    }
  }
  for (std::uint16_t ch : partial) {
    for (const LooseMessage& m : loose_) {
      if (m.channel == ch && m.log_time >= begin && m.log_time <= end) ++total;
    }
    for (const ChunkInfo& c : chunks_) {
      if (c.end < begin || c.start > end || !c.Has(ch)) continue;
      if (!c.index.empty()) {
        for (std::uint64_t t : IndexTimesOf(c, ch)) total += (t >= begin && t <= end) ? 1 : 0;
      } else {
        // No message index: the chunk's count for the channel, an upper bound when the window
        // cuts the chunk.
        for (const auto& [id, k] : c.counts) total += id == ch ? k : 0;
      }
    }
  }
  return static_cast<std::size_t>(total);
}

// ---------------------------------------------------------------------------------------------
// The writer.
// ---------------------------------------------------------------------------------------------

void PutU16(std::vector<std::uint8_t>* b, std::uint16_t v) {
  const std::size_t k = b->size();
  b->resize(k + 2);
  std::memcpy(b->data() + k, &v, 2);
}
void PutU32(std::vector<std::uint8_t>* b, std::uint32_t v) {
  const std::size_t k = b->size();
  b->resize(k + 4);
  std::memcpy(b->data() + k, &v, 4);
}
void PutU64(std::vector<std::uint8_t>* b, std::uint64_t v) {
  const std::size_t k = b->size();
  b->resize(k + 8);
  std::memcpy(b->data() + k, &v, 8);
}
void PutBytes(std::vector<std::uint8_t>* b, const void* p, std::size_t n) {
  const auto* s = static_cast<const std::uint8_t*>(p);
  b->insert(b->end(), s, s + n);
}
void PutString(std::vector<std::uint8_t>* b, const std::string& s) {
  PutU32(b, static_cast<std::uint32_t>(s.size()));
  PutBytes(b, s.data(), s.size());
}
/// Appends a record: opcode, length, body.
void PutRecord(std::vector<std::uint8_t>* b,
               std::uint8_t op,
               const std::vector<std::uint8_t>& body) {
  b->push_back(op);
  PutU64(b, body.size());
  PutBytes(b, body.data(), body.size());
}

class McapWriter : public MessageSink {
 public:
  McapWriter(const std::string& path, const SinkOptions& options) : path_(path) {
    const std::string& c = options.compression;
    if (c.empty() || c == "zstd") {
      compression_ = "zstd";
    } else if (c == "lz4" || c == "none") {
      compression_ = c == "lz4" ? "lz4" : "";
    } else {
      throw Error(ErrorCode::kInvalidConfig,
                  "mcap " + path + ": compression \"" + c + "\" is not one of zstd, lz4, none");
    }
    // Chunks stay well below the 1 GiB a reader accepts.
    chunk_bytes_ = std::min<std::size_t>(options.chunk_bytes, kMaxChunkBytes / 4);
    std::error_code ec;
    if (std::filesystem::symlink_status(path, ec).type() != std::filesystem::file_type::not_found) {
      throw Error(ErrorCode::kIo, "mcap " + path + ": already exists; not overwriting it");
    }
    std::string tmpl = path + ".partial.XXXXXX";
    const int fd = ::mkstemp(tmpl.data());
    if (fd < 0) {
      throw Error(ErrorCode::kIo,
                  "mcap " + path + ": cannot create " + tmpl + ": " + std::strerror(errno));
    }
    tmp_ = tmpl;
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      ::close(fd);
      std::remove(tmp_.c_str());
      throw Error(ErrorCode::kIo, "mcap " + path + ": cannot write " + tmp_);
    }
    ::fchmod(fd, 0644);
    std::vector<std::uint8_t> b(kMagic, kMagic + sizeof kMagic);
    std::vector<std::uint8_t> header;
    PutString(&header, "ros2");
    PutString(&header, "limo-calib");
    PutRecord(&b, kOpHeader, header);
    Emit(b.data(), b.size());
  }

  ~McapWriter() override {
    if (file_ != nullptr) std::fclose(file_);
    if (!finished_ && !tmp_.empty()) std::remove(tmp_.c_str());
    if (zstd_ != nullptr) ZSTD_freeCCtx(zstd_);
  }
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::size_t AddTopic(const StoredTopic& topic) override {
    CheckOpen();
    if (topics_.size() >= 65535) {
      throw Error(ErrorCode::kInvalidInput, "mcap " + path_ + ": more than 65535 topics");
    }
    const bool ros1 = topic.encoding == MessageEncoding::kRos1;
    const std::string schema_encoding = ros1 ? "ros1msg" : "ros2msg";
    std::uint16_t schema_id = 0;
    for (std::size_t i = 0; i < schemas_.size(); ++i) {
      if (schemas_[i].name == topic.type && schemas_[i].encoding == schema_encoding &&
          schemas_[i].data == topic.definition) {
        schema_id = static_cast<std::uint16_t>(i + 1);
      }
    }
    std::vector<std::uint8_t> records;
    if (schema_id == 0) {
      if (schemas_.size() >= 65535) {
        throw Error(ErrorCode::kInvalidInput, "mcap " + path_ + ": more than 65535 schemas");
      }
      schemas_.push_back({topic.type, schema_encoding, topic.definition});
      schema_id = static_cast<std::uint16_t>(schemas_.size());
      std::vector<std::uint8_t> body;
      PutU16(&body, schema_id);
      PutString(&body, topic.type);
      PutString(&body, schema_encoding);
      PutString(&body, topic.definition);
      PutRecord(&records, kOpSchema, body);
      PutRecord(&summary_schemas_, kOpSchema, body);
    }
    const auto channel = static_cast<std::uint16_t>(topics_.size() + 1);
    std::vector<std::uint8_t> body, meta;
    PutU16(&body, channel);
    PutU16(&body, schema_id);
    PutString(&body, topic.name);
    PutString(&body, ros1 ? "ros1" : "cdr");
    if (!topic.qos.empty()) {
      PutString(&meta, "offered_qos_profiles");
      PutString(&meta, topic.qos);
    }
    if (ros1 && !topic.md5sum.empty()) {
      PutString(&meta, "md5sum");
      PutString(&meta, topic.md5sum);
    }
    PutU32(&body, static_cast<std::uint32_t>(meta.size()));
    PutBytes(&body, meta.data(), meta.size());
    PutRecord(&records, kOpChannel, body);
    PutRecord(&summary_channels_, kOpChannel, body);
    topics_.push_back({});
    if (chunk_bytes_ == 0) {
      Emit(records.data(), records.size());
    } else {
      PutBytes(&chunk_, records.data(), records.size());
    }
    return topics_.size() - 1;
  }

  void Write(std::size_t topic,
             std::int64_t log_ns,
             std::int64_t publish_ns,
             const std::uint8_t* data,
             std::size_t size) override {
    CheckOpen();
    if (topic >= topics_.size()) {
      throw Error(ErrorCode::kInvalidInput,
                  "mcap " + path_ + ": no topic " + std::to_string(topic) + " was added");
    }
    if (log_ns < 0 || publish_ns < 0) {
      throw Error(ErrorCode::kInvalidInput,
                  "mcap " + path_ + ": MCAP stores times since 1970 as unsigned numbers; " +
                      "a message at " + std::to_string(log_ns < 0 ? log_ns : publish_ns) +
                      " ns cannot be written");
    }
    if (size > kMaxChunkBytes - 1024) {
      throw Error(
          ErrorCode::kInvalidInput,
          "mcap " + path_ + ": a message of " + std::to_string(size) + " bytes is too large");
    }
    TopicState& t = topics_[topic];
    const auto channel = static_cast<std::uint16_t>(topic + 1);
    const auto log = static_cast<std::uint64_t>(log_ns);
    std::vector<std::uint8_t>& out = chunk_bytes_ == 0 ? scratch_ : chunk_;
    if (chunk_bytes_ == 0) scratch_.clear();
    if (chunk_bytes_ != 0 && !chunk_.empty() &&
        chunk_.size() + kRecordHeader + kMessageHeader + size > kMaxChunkBytes) {
      FlushChunk();
    }
    const std::uint64_t at = out.size();
    out.push_back(kOpMessage);
    PutU64(&out, kMessageHeader + size);
    PutU16(&out, channel);
    PutU32(&out, t.sequence++);
    PutU64(&out, log);
    PutU64(&out, static_cast<std::uint64_t>(publish_ns));
    PutBytes(&out, data, size);
    ++t.count;
    if (messages_ == 0 || log < start_) start_ = log;
    if (messages_ == 0 || log > end_) end_ = log;
    ++messages_;
    if (chunk_bytes_ == 0) {
      Emit(scratch_.data(), scratch_.size());
      return;
    }
    index_[channel].emplace_back(log, at);
    if (chunk_messages_ == 0 || log < chunk_start_) chunk_start_ = log;
    if (chunk_messages_ == 0 || log > chunk_end_) chunk_end_ = log;
    ++chunk_messages_;
    if (chunk_.size() >= chunk_bytes_) FlushChunk();
  }

  void Finish() override {
    CheckOpen();
    FlushChunk();
    std::vector<std::uint8_t> b;
    std::vector<std::uint8_t> body;
    PutU32(&body, data_crc_);
    PutRecord(&b, kOpDataEnd, body);
    Emit(b.data(), b.size());
    in_data_ = false;

    // The summary, grouped by opcode, and the offsets of its groups.
    const std::uint64_t summary_start = pos_;
    std::vector<std::pair<std::uint8_t, std::pair<std::uint64_t, std::uint64_t>>> groups;
    auto group = [&](std::uint8_t op, const std::vector<std::uint8_t>& records) {
      if (records.empty()) return;
      groups.push_back({op, {pos_, records.size()}});
      Emit(records.data(), records.size());
    };
    group(kOpSchema, summary_schemas_);
    group(kOpChannel, summary_channels_);
    std::vector<std::uint8_t> stats, counts;
    PutU64(&stats, messages_);
    PutU16(&stats, static_cast<std::uint16_t>(schemas_.size()));
    PutU32(&stats, static_cast<std::uint32_t>(topics_.size()));
    PutU32(&stats, 0);  // attachments
    PutU32(&stats, 0);  // metadata
    PutU32(&stats, chunk_count_);
    PutU64(&stats, messages_ == 0 ? 0 : start_);
    PutU64(&stats, messages_ == 0 ? 0 : end_);
    for (std::size_t i = 0; i < topics_.size(); ++i) {
      PutU16(&counts, static_cast<std::uint16_t>(i + 1));
      PutU64(&counts, topics_[i].count);
    }
    PutU32(&stats, static_cast<std::uint32_t>(counts.size()));
    PutBytes(&stats, counts.data(), counts.size());
    std::vector<std::uint8_t> stats_record;
    PutRecord(&stats_record, kOpStatistics, stats);
    group(kOpStatistics, stats_record);
    group(kOpChunkIndex, chunk_indexes_);
    const std::uint64_t summary_offset_start = pos_;
    b.clear();
    for (const auto& [op, range] : groups) {
      body.clear();
      body.push_back(op);
      PutU64(&body, range.first);
      PutU64(&body, range.second);
      PutRecord(&b, kOpSummaryOffset, body);
    }
    b.push_back(kOpFooter);
    PutU64(&b, 20);
    PutU64(&b, summary_start);
    PutU64(&b, summary_offset_start);
    Emit(b.data(), b.size());
    b.clear();
    PutU32(&b, summary_crc_);
    PutBytes(&b, kMagic, sizeof kMagic);
    Emit(b.data(), b.size());

    if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) {
      throw Error(ErrorCode::kIo,
                  "mcap " + path_ + ": cannot write " + tmp_ + ": " + std::strerror(errno));
    }
    const int closed = std::fclose(file_);
    file_ = nullptr;
    if (closed != 0) {
      throw Error(ErrorCode::kIo,
                  "mcap " + path_ + ": cannot write " + tmp_ + ": " + std::strerror(errno));
    }
    std::error_code ec;
    if (std::filesystem::symlink_status(path_, ec).type() !=
        std::filesystem::file_type::not_found) {
      throw Error(ErrorCode::kIo, "mcap " + path_ + ": appeared while writing; not overwriting it");
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      throw Error(ErrorCode::kIo,
                  "mcap " + path_ + ": cannot rename " + tmp_ + ": " + std::strerror(errno));
    }
    finished_ = true;
  }

 private:
  struct TopicState {
    std::uint32_t sequence = 0;
    std::uint64_t count = 0;
  };
  struct SchemaKey {
    std::string name, encoding, data;
  };

  void CheckOpen() const {
    if (file_ == nullptr || finished_) {
      throw Error(ErrorCode::kInvalidInput, "mcap " + path_ + ": the writer is already finished");
    }
  }

  void Emit(const std::uint8_t* p, std::size_t n) {
    if (n == 0) return;
    if (std::fwrite(p, 1, n, file_) != n) {
      throw Error(ErrorCode::kIo,
                  "mcap " + path_ + ": cannot write " + tmp_ + ": " + std::strerror(errno));
    }
    pos_ += n;
    if (in_data_) {
      data_crc_ = Crc32(data_crc_, p, n);
    } else {
      summary_crc_ = Crc32(summary_crc_, p, n);
    }
  }

  void FlushChunk() {
    if (chunk_.empty()) return;
    const std::uint32_t crc = Crc32(0, chunk_.data(), chunk_.size());
    const std::uint8_t* records = chunk_.data();
    std::size_t records_size = chunk_.size();
    if (compression_ == "zstd") {
      if (zstd_ == nullptr) zstd_ = ZSTD_createCCtx();
      if (zstd_ == nullptr) throw Error(ErrorCode::kIo, "mcap " + path_ + ": out of memory");
      compressed_.resize(ZSTD_compressBound(chunk_.size()));
      // Level 1: rosbag2's default (the mcap library's CompressionLevel::Default).
      const std::size_t r = ZSTD_compressCCtx(
          zstd_, compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(), 1);
      if (ZSTD_isError(r)) {
        throw Error(ErrorCode::kIo,
                    "mcap " + path_ + ": zstd compression failed: " + ZSTD_getErrorName(r));
      }
      records = compressed_.data();
      records_size = r;
    } else if (compression_ == "lz4") {
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof prefs);
      prefs.frameInfo.contentSize = chunk_.size();
      compressed_.resize(LZ4F_compressFrameBound(chunk_.size(), &prefs));
      const std::size_t r = LZ4F_compressFrame(
          compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(), &prefs);
      if (LZ4F_isError(r)) {
        throw Error(ErrorCode::kIo,
                    "mcap " + path_ + ": lz4 compression failed: " + LZ4F_getErrorName(r));
      }
      records = compressed_.data();
      records_size = r;
    }
    const std::uint64_t start = chunk_messages_ == 0 ? 0 : chunk_start_;
    const std::uint64_t end = chunk_messages_ == 0 ? 0 : chunk_end_;
    std::vector<std::uint8_t> head;
    head.push_back(kOpChunk);
    PutU64(&head, 8 + 8 + 8 + 4 + 4 + compression_.size() + 8 + records_size);
    PutU64(&head, start);
    PutU64(&head, end);
    PutU64(&head, chunk_.size());
    PutU32(&head, crc);
    PutString(&head, compression_);
    PutU64(&head, records_size);
    const std::uint64_t chunk_at = pos_;
    Emit(head.data(), head.size());
    Emit(records, records_size);
    const std::uint64_t chunk_length = pos_ - chunk_at;

    // One Message Index per channel of the chunk, sorted by log time.
    const std::uint64_t index_at = pos_;
    std::vector<std::uint8_t> offsets;
    std::vector<std::uint8_t> b;
    for (auto& [channel, entries] : index_) {
      std::stable_sort(entries.begin(), entries.end(), [](const auto& x, const auto& y) {
        return x.first < y.first;
      });
      PutU16(&offsets, channel);
      PutU64(&offsets, pos_);
      b.clear();
      b.push_back(kOpMessageIndex);
      PutU64(&b, 2 + 4 + 16 * entries.size());
      PutU16(&b, channel);
      PutU32(&b, static_cast<std::uint32_t>(16 * entries.size()));
      for (const auto& [t, off] : entries) {
        PutU64(&b, t);
        PutU64(&b, off);
      }
      Emit(b.data(), b.size());
    }
    std::vector<std::uint8_t> ci;
    PutU64(&ci, start);
    PutU64(&ci, end);
    PutU64(&ci, chunk_at);
    PutU64(&ci, chunk_length);
    PutU32(&ci, static_cast<std::uint32_t>(offsets.size()));
    PutBytes(&ci, offsets.data(), offsets.size());
    PutU64(&ci, pos_ - index_at);
    PutString(&ci, compression_);
    PutU64(&ci, records_size);
    PutU64(&ci, chunk_.size());
    PutRecord(&chunk_indexes_, kOpChunkIndex, ci);
    ++chunk_count_;
    chunk_.clear();
    index_.clear();
    chunk_messages_ = 0;
  }

  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  bool finished_ = false;
  std::string compression_;
  std::size_t chunk_bytes_ = 0;
  std::uint64_t pos_ = 0;
  bool in_data_ = true;
  std::uint32_t data_crc_ = 0, summary_crc_ = 0;
  std::vector<SchemaKey> schemas_;
  std::vector<TopicState> topics_;
  std::vector<std::uint8_t> summary_schemas_, summary_channels_, chunk_indexes_;
  std::vector<std::uint8_t> chunk_, compressed_, scratch_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0, chunk_messages_ = 0;
  std::uint64_t start_ = 0, end_ = 0, messages_ = 0;
  std::uint32_t chunk_count_ = 0;
  ZSTD_CCtx* zstd_ = nullptr;
};

}  // namespace

bool HasMcapMagic(const std::uint8_t* bytes, std::size_t size) {
  return size >= sizeof kMagic && std::memcmp(bytes, kMagic, sizeof kMagic) == 0;
}

std::unique_ptr<MessageSource> OpenMcap(const std::string& path) {
  return std::make_unique<McapReader>(path, std::make_unique<FileSource>(path));
}

std::unique_ptr<MessageSource> OpenMcapBytes(const std::string& name,
                                             std::vector<std::uint8_t> bytes) {
  return std::make_unique<McapReader>(name, std::make_unique<MemorySource>(std::move(bytes)));
}

std::unique_ptr<MessageSink> CreateMcap(const std::string& path, const SinkOptions& options) {
  return std::make_unique<McapWriter>(path, options);
}

}  // namespace limo::bag
