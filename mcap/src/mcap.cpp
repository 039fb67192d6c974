#include "rotorlab/mcap/mcap.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace rotorlab::mcap {
namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06, kMessageIndex = 0x07,
  kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

// Little-endian serialization, as the specification's "Serialization" section has it.
void U8(std::string& out, uint8_t v) { out.push_back(static_cast<char>(v)); }
void U16(std::string& out, uint16_t v) {
  for (int i = 0; i < 2; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void U32(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void U64(std::string& out, uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void Str(std::string& out, std::string_view s) {
  U32(out, static_cast<uint32_t>(s.size()));
  out.append(s);
}
std::string Record(uint8_t op, std::string_view content) {
  std::string r;
  r.reserve(9 + content.size());
  U8(r, op);
  U64(r, content.size());
  r.append(content);
  return r;
}

std::string Compress(Compression c, const std::string& in) {
  std::string out;
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n) != 0U) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (c == Compression::kLz4) {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n) != 0U) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    out = in;
  }
  return out;
}

// A bounded reader over the file's bytes: every read is checked against the end it was given.
class Cursor {
 public:
  Cursor(std::string_view bytes, const std::string& path, uint64_t base) : bytes_(bytes), path_(path), base_(base) {}
  [[nodiscard]] bool done() const { return at_ >= bytes_.size(); }
  [[nodiscard]] uint64_t at() const { return at_; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(path_ + ": byte " + std::to_string(base_ + at_) + ": " + what);
  }
  void Need(uint64_t n) const {
    if (n > bytes_.size() - at_) Fail("truncated (" + std::to_string(n) + " bytes needed, " + std::to_string(bytes_.size() - at_) + " left)");
  }
  uint64_t Int(int bytes) {
    Need(static_cast<uint64_t>(bytes));
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(bytes_[at_ + static_cast<uint64_t>(i)])) << (8 * i);
    at_ += static_cast<uint64_t>(bytes);
    return v;
  }
  uint8_t U8() { return static_cast<uint8_t>(Int(1)); }
  uint16_t U16() { return static_cast<uint16_t>(Int(2)); }
  uint32_t U32() { return static_cast<uint32_t>(Int(4)); }
  uint64_t U64() { return Int(8); }
  std::string_view Bytes(uint64_t n) {
    Need(n);
    const std::string_view b = bytes_.substr(at_, n);
    at_ += n;
    return b;
  }
  std::string Str() { return std::string(Bytes(U32())); }
  std::string_view Rest() { return Bytes(bytes_.size() - at_); }
  Metadata StrMap() {
    Cursor m(Bytes(U32()), path_, base_ + at_);
    Metadata out;
    while (!m.done()) {
      std::string k = m.Str();
      out[k] = m.Str();
    }
    return out;
  }

 private:
  std::string_view bytes_;
  const std::string& path_;
  uint64_t base_;
  uint64_t at_ = 0;
};

std::string Decompress(const std::string& compression, std::string_view in, uint64_t size, const Cursor& where) {
  std::string out;
  if (size > (uint64_t{1} << 32)) where.Fail("a chunk of " + std::to_string(size) + " bytes uncompressed (at most 4 GiB)");
  out.resize(size);
  if (compression.empty()) {
    if (in.size() != size) where.Fail("an uncompressed chunk whose size is not its uncompressed_size");
    out.assign(in);
  } else if (compression == "zstd") {
    const size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) != 0U) where.Fail(std::string("zstd: ") + ZSTD_getErrorName(n));
    if (n != size) where.Fail("zstd: the chunk decompresses to " + std::to_string(n) + " bytes, not its uncompressed_size " + std::to_string(size));
  } else if (compression == "lz4") {
    LZ4F_dctx* raw = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)) != 0U) where.Fail("lz4: no decompression context");
    const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(raw, &LZ4F_freeDecompressionContext);
    size_t src_at = 0, dst_at = 0;
    while (src_at < in.size()) {
      size_t src_n = in.size() - src_at, dst_n = out.size() - dst_at;
      const size_t hint = LZ4F_decompress(ctx.get(), out.data() + dst_at, &dst_n, in.data() + src_at, &src_n, nullptr);
      if (LZ4F_isError(hint) != 0U) where.Fail(std::string("lz4: ") + LZ4F_getErrorName(hint));
      src_at += src_n;
      dst_at += dst_n;
      if (hint == 0) break;
      if (src_n == 0 && dst_n == 0) where.Fail("lz4: the frame does not end");
    }
    if (dst_at != size) where.Fail("lz4: the chunk decompresses to " + std::to_string(dst_at) + " bytes, not its uncompressed_size " + std::to_string(size));
  } else {
    where.Fail("compression \"" + compression + "\" (rotorlab reads zstd, lz4 and none)");
  }
  return out;
}

// The records of a data section or of a chunk's content.
void ReadRecords(Cursor& c, File& file, bool in_chunk, const std::string& path, uint64_t base, bool* data_end, uint64_t* data_end_at);

void ReadRecord(uint8_t op, Cursor& r, File& file, const std::string& path, uint64_t content_base) {
  switch (op) {
    case kHeader:
      file.profile = r.Str();
      file.library = r.Str();
      return;
    case kSchema: {
      Schema s;
      s.id = r.U16();
      s.name = r.Str();
      s.encoding = r.Str();
      s.data = std::string(r.Bytes(r.U32()));
      if (s.id != 0) file.schemas[s.id] = s;  // an id of zero is invalid and ignored
      return;
    }
    case kChannel: {
      Channel ch;
      ch.id = r.U16();
      ch.schema_id = r.U16();
      ch.topic = r.Str();
      ch.message_encoding = r.Str();
      ch.metadata = r.StrMap();
      if (ch.schema_id != 0 && file.schemas.count(ch.schema_id) == 0) r.Fail("channel " + ch.topic + " refers to schema " + std::to_string(ch.schema_id) + ", not defined before it");
      file.channels[ch.id] = ch;
      return;
    }
    case kMessage: {
      Message m;
      m.channel_id = r.U16();
      m.sequence = r.U32();
      m.log_time_ns = r.U64();
      m.publish_time_ns = r.U64();
      m.data = std::string(r.Rest());
      if (file.channels.count(m.channel_id) == 0) r.Fail("a message on channel " + std::to_string(m.channel_id) + ", not defined before it");
      file.messages.push_back(std::move(m));
      return;
    }
    case kChunk: {
      (void)r.U64();  // message_start_time
      (void)r.U64();  // message_end_time
      const uint64_t size = r.U64();
      const uint32_t crc = r.U32();
      const std::string compression = r.Str();
      const std::string_view records = r.Bytes(r.U64());
      const std::string content = Decompress(compression, records, size, r);
      if (crc != 0 && Crc32(content) != crc) r.Fail("the chunk's CRC does not match its records");
      Cursor inner(content, path, content_base);
      ReadRecords(inner, file, true, path, content_base, nullptr, nullptr);
      ++file.chunks;
      return;
    }
    default: return;  // indexes, statistics, attachments, metadata: not needed to read the messages
  }
}

void ReadRecords(Cursor& c, File& file, bool in_chunk, const std::string& path, uint64_t base, bool* data_end, uint64_t* data_end_at) {
  while (!c.done()) {
    const uint64_t start = c.at();
    const uint8_t op = c.U8();
    const uint64_t length = c.U64();
    if (op == 0) c.Fail("opcode 0 (not a record)");
    Cursor r(c.Bytes(length), path, base + start + 9);
    if (op == kDataEnd && !in_chunk) {
      *data_end = true;
      *data_end_at = start;
      (void)r;
      return;
    }
    if (in_chunk && op != kSchema && op != kChannel && op != kMessage && op < 0x80) r.Fail("record " + std::to_string(op) + " inside a chunk");
    ReadRecord(op, r, file, path, base + start + 9);
  }
}

}  // namespace

std::optional<Compression> ParseCompression(std::string_view name) noexcept {
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  if (name == "none") return Compression::kNone;
  return std::nullopt;
}

const char* CompressionName(Compression c) noexcept {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: return "";
  }
  return "";
}

uint32_t Crc32(std::string_view bytes, uint32_t crc) noexcept {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (const char ch : bytes) crc = table[(crc ^ static_cast<unsigned char>(ch)) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

Writer::Writer(const std::string& path, Options options) : path_(path), options_(std::move(options)), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw std::runtime_error(path + ": cannot write");
  Put(kMagic);
  std::string header;
  Str(header, options_.profile);
  Str(header, options_.library);
  Put(Record(kHeader, header));
}

Writer::~Writer() {
  if (closed_) return;
  try {
    Close();
  } catch (const std::exception&) {
    // A destructor must not throw; Close() called by the owner reports the error.
  }
}

void Writer::Put(std::string_view bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw std::runtime_error(path_ + ": write failed (disk full?)");
  data_crc_ = Crc32(bytes, data_crc_);
  offset_ += bytes.size();
}

uint16_t Writer::AddSchema(const std::string& name, const std::string& encoding, std::string_view data) {
  const uint16_t id = ++schema_count_;
  std::string content;
  U16(content, id);
  Str(content, name);
  Str(content, encoding);
  Str(content, data);
  const std::string r = Record(kSchema, content);
  schemas_ += r;
  chunk_ += r;
  return id;
}

uint16_t Writer::AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding, const Metadata& metadata) {
  if (schema_id > schema_count_) throw std::runtime_error(path_ + ": channel " + topic + " on schema " + std::to_string(schema_id) + ", not added");
  const uint16_t id = channel_count_++;
  std::string content;
  U16(content, id);
  U16(content, schema_id);
  Str(content, topic);
  Str(content, message_encoding);
  std::string map;
  for (const auto& [k, v] : metadata) {
    Str(map, k);
    Str(map, v);
  }
  Str(content, map);
  const std::string r = Record(kChannel, content);
  channels_ += r;
  chunk_ += r;
  return id;
}

void Writer::Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns, std::string_view data) {
  if (closed_) throw std::runtime_error(path_ + ": written after Close()");
  if (channel_id >= channel_count_) throw std::runtime_error(path_ + ": a message on channel " + std::to_string(channel_id) + ", not added");
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  U8(chunk_, kMessage);
  U64(chunk_, 2 + 4 + 8 + 8 + data.size());
  U16(chunk_, channel_id);
  U32(chunk_, sequence);
  U64(chunk_, log_time_ns);
  U64(chunk_, publish_time_ns);
  chunk_.append(data);
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (message_count_ == 0) first_time_ = last_time_ = log_time_ns;
  first_time_ = std::min(first_time_, log_time_ns);
  last_time_ = std::max(last_time_, log_time_ns);
  ++message_count_;
  ++per_channel_[channel_id];
  if (chunk_.size() >= options_.chunk_bytes) FlushChunk();
}

void Writer::FlushChunk() {
  if (chunk_.empty()) return;
  const std::string compressed = Compress(options_.compression, chunk_);
  std::string content;
  U64(content, chunk_has_messages_ ? chunk_start_ : 0);
  U64(content, chunk_has_messages_ ? chunk_end_ : 0);
  U64(content, chunk_.size());
  U32(content, Crc32(chunk_));
  Str(content, CompressionName(options_.compression));
  U64(content, compressed.size());
  content += compressed;
  ChunkIndex index{chunk_has_messages_ ? chunk_start_ : 0, chunk_has_messages_ ? chunk_end_ : 0, offset_, 0, 0, compressed.size(), chunk_.size(), {}};
  Put(Record(kChunk, content));
  index.length = offset_ - index.offset;
  const uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string idx;
    U16(idx, channel);
    U32(idx, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) {
      U64(idx, time);
      U64(idx, at);
    }
    index.index_offsets[channel] = offset_;
    Put(Record(kMessageIndex, idx));
  }
  index.index_length = offset_ - indexes_start;
  chunks_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void Writer::Close() {
  if (closed_) return;
  closed_ = true;
  FlushChunk();
  std::string data_end;
  U32(data_end, data_crc_);  // of every byte before this record
  Put(Record(kDataEnd, data_end));

  // The summary, grouped by opcode, and an offset record per group.
  const uint64_t summary_start = offset_;
  uint32_t summary_crc = 0;
  std::string offsets;
  auto group = [&](uint8_t op, const std::string& records) {
    if (records.empty()) return;
    std::string so;
    U8(so, op);
    U64(so, offset_);
    U64(so, records.size());
    offsets += Record(kSummaryOffset, so);
    Put(records);
    summary_crc = Crc32(records, summary_crc);
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string stats;
  U64(stats, message_count_);
  U16(stats, schema_count_);
  U32(stats, channel_count_);
  U32(stats, 0);  // attachments
  U32(stats, 0);  // metadata
  U32(stats, static_cast<uint32_t>(chunks_.size()));
  U64(stats, first_time_);
  U64(stats, last_time_);
  std::string counts;
  for (const auto& [channel, n] : per_channel_) {
    U16(counts, channel);
    U64(counts, n);
  }
  Str(stats, counts);
  group(kStatistics, Record(kStatistics, stats));
  std::string chunk_indexes;
  for (const ChunkIndex& c : chunks_) {
    std::string ci;
    U64(ci, c.start_time);
    U64(ci, c.end_time);
    U64(ci, c.offset);
    U64(ci, c.length);
    std::string map;
    for (const auto& [channel, at] : c.index_offsets) {
      U16(map, channel);
      U64(map, at);
    }
    Str(ci, map);
    U64(ci, c.index_length);
    Str(ci, CompressionName(options_.compression));
    U64(ci, c.compressed);
    U64(ci, c.uncompressed);
    chunk_indexes += Record(kChunkIndex, ci);
  }
  group(kChunkIndex, chunk_indexes);
  const uint64_t summary_offset_start = offset_;
  Put(offsets);
  summary_crc = Crc32(offsets, summary_crc);
  std::string footer;
  U8(footer, kFooter);
  U64(footer, 8 + 8 + 4);
  U64(footer, summary_start);
  U64(footer, summary_offset_start);
  summary_crc = Crc32(footer, summary_crc);  // up to and including summary_offset_start
  U32(footer, summary_crc);
  Put(footer);
  Put(kMagic);
  out_.close();
  if (!out_) throw std::runtime_error(path_ + ": close failed");
}

bool IsMcap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, 8) && std::string_view(magic, 8) == kMagic;
}

File Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::ostringstream text;
  text << in.rdbuf();
  const std::string bytes = text.str();
  Cursor file_cursor(bytes, path, 0);
  const size_t footer_size = 1 + 8 + 20;
  if (bytes.size() < 2 * kMagic.size() + footer_size || std::string_view(bytes).substr(0, 8) != kMagic) file_cursor.Fail("not an MCAP file (no magic at its start)");
  if (std::string_view(bytes).substr(bytes.size() - 8) != kMagic) {
    throw std::runtime_error(path + ": no magic at its end: the file is truncated (was the recorder stopped before it closed the file?)");
  }
  File file;
  const std::string_view body = std::string_view(bytes).substr(8, bytes.size() - 16);
  Cursor c(body, path, 8);
  bool data_end = false;
  uint64_t data_end_at = 0;
  ReadRecords(c, file, false, path, 8, &data_end, &data_end_at);
  if (!data_end) c.Fail("no data end record");
  // The data end's CRC covers every byte before it.
  Cursor de(body.substr(data_end_at + 9, 4), path, 8 + data_end_at + 9);
  const uint32_t data_crc = de.U32();
  if (data_crc != 0 && Crc32(std::string_view(bytes).substr(0, 8 + data_end_at)) != data_crc) de.Fail("the data section's CRC does not match");
  // The footer: the summary's CRC.
  const size_t footer_at = bytes.size() - 8 - footer_size;
  Cursor f(std::string_view(bytes).substr(footer_at, footer_size), path, footer_at);
  if (f.U8() != kFooter || f.U64() != 20) f.Fail("no footer record before the closing magic");
  const uint64_t summary_start = f.U64();
  (void)f.U64();
  const uint32_t summary_crc = f.U32();
  if (summary_start != 0 && summary_crc != 0) {
    if (summary_start > footer_at) f.Fail("summary_start beyond the footer");
    const std::string_view covered = std::string_view(bytes).substr(summary_start, footer_at + 1 + 8 + 16 - summary_start);
    if (Crc32(covered) != summary_crc) f.Fail("the summary's CRC does not match");
  }
  return file;
}

const Channel* FindChannel(const File& file, const std::string& topic) {
  for (const auto& [id, ch] : file.channels) {
    if (ch.topic == topic) return &ch;
  }
  return nullptr;
}

}  // namespace rotorlab::mcap
