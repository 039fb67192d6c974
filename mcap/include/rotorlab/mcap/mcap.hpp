#pragma once
// MCAP recordings (https://mcap.dev, format version 0), written and read by rotorlab itself: the
// header, schemas and channels, messages in chunks compressed with zstd or lz4 (Debian's libzstd,
// liblz4) or stored, a message index after each chunk, a summary section (schemas, channels,
// statistics, chunk indexes) with its offsets, the footer, and CRC-32 of every chunk, of the data
// section and of the summary. Foxglove, Lichtblick and PlotJuggler open these files; @mcap/core
// reads them back in the tests (tests/support/mcap.sh). docs/monitoring.md.
//
// Not realtime-safe: files and heap. Recorders write from their own threads.

#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rotorlab::mcap {

enum class Compression : uint8_t { kZstd, kLz4, kNone };
/// "zstd", "lz4", "none" (the config's and the CLI's words); nullopt for anything else.
std::optional<Compression> ParseCompression(std::string_view name) noexcept;
const char* CompressionName(Compression c) noexcept;  ///< "zstd", "lz4", "" (none, as MCAP writes it)

/// CRC-32 (IEEE 802.3, reflected, as zlib and MCAP), continued from `crc` (0 to start).
uint32_t Crc32(std::string_view bytes, uint32_t crc = 0) noexcept;

using Metadata = std::map<std::string, std::string>;

class Writer {
 public:
  struct Options {
    Compression compression = Compression::kZstd;
    size_t chunk_bytes = 1 << 20;  ///< a chunk is closed once its records reach this size
    std::string profile;           ///< "" (no well-known profile)
    std::string library = "rotorlab";
  };
  /// Creates the file and writes its magic and header. @throws std::runtime_error naming the path.
  Writer(const std::string& path, Options options);
  /// Close()s a file not yet closed; errors are then lost (call Close() to see them).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// A schema (ids from 1) and a channel on it (ids from 0). Before the messages that use them.
  uint16_t AddSchema(const std::string& name, const std::string& encoding, std::string_view data);
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding, const Metadata& metadata = {});
  /// A message; times in ns. @throws std::runtime_error on a write error or an unknown channel.
  void Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns, std::string_view data);
  /// The last chunk, the data end, the summary, its offsets, the footer. @throws std::runtime_error.
  void Close();
  [[nodiscard]] uint64_t messages() const noexcept { return message_count_; }

 private:
  void FlushChunk();
  void Put(std::string_view bytes);  // to the file, counted and in the data section's CRC

  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length, index_length, compressed, uncompressed;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  std::string path_;
  Options options_;
  std::ofstream out_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::string schemas_, channels_;  // their records, for the chunk that follows and the summary
  uint16_t schema_count_ = 0, channel_count_ = 0;  // ids 1..schema_count_, 0..channel_count_-1
  std::string chunk_;               // the open chunk's records, uncompressed
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // per channel: (log time, offset in chunk)
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<ChunkIndex> chunks_;
  uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::map<uint16_t, uint64_t> per_channel_;
};

struct Schema {
  uint16_t id = 0;
  std::string name, encoding, data;
};
struct Channel {
  uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  Metadata metadata;
};
struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0, publish_time_ns = 0;
  std::string data;
};
struct File {
  std::string profile, library;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<Message> messages;  ///< in file order (for rotorlab's files: log-time order)
  uint64_t chunks = 0;
};

/// Is the file an MCAP file (its first 8 bytes are the magic)?
bool IsMcap(const std::string& path);
/// Read every record: magic at both ends, chunks decompressed with their CRCs checked, the data
/// section's and the summary's CRCs checked. @throws std::runtime_error saying what and where.
File Read(const std::string& path);

/// The channel of a topic (nullptr if none).
const Channel* FindChannel(const File& file, const std::string& topic);

}  // namespace rotorlab::mcap
