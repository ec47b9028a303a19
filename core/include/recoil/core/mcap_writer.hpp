// A small MCAP writer (MCAP format version 0, the file starts with
// "\x89MCAP0\r\n"), written for recoil's recordings: no Debian package carries
// an MCAP library for C++.
//
// What it writes, in order:
//   magic, Header, Data section [Chunk (uncompressed) + its Message Index
//   records]..., Data End (CRC-32 of every byte before it, from the magic on),
//   Summary section (Schema, Channel, Chunk Index and Statistics groups),
//   Summary Offset records (one per group), Footer (CRC-32 of the summary
//   sections and the footer up to its CRC field), magic.
// Schemas and channels go into the chunk open when they are added, before any
// message on them. Integers are little-endian; strings and maps have uint32
// byte-length prefixes; times are uint64 nanoseconds.
#pragma once

#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace recoil {

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as MCAP uses it.
uint32_t crc32_update(uint32_t crc, const void* data, size_t size);  // start with crc = 0
inline uint32_t crc32(std::string_view bytes) { return crc32_update(0, bytes.data(), bytes.size()); }

class McapWriter {
 public:
  // Writes the magic and the Header record. `chunk_bytes`: a chunk is closed
  // once its records reach this size.
  McapWriter(std::ostream& out, std::string_view profile, std::string_view library, size_t chunk_bytes = 1 << 20);
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids count from 1.
  uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  uint16_t add_channel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  // publish_time = log_time; the sequence number counts the channel's messages from 0.
  void write_message(uint16_t channel_id, uint64_t log_time_ns, std::string_view data);
  // Closes the data section and writes the summary and the footer. Throws on a stream error.
  void finish();

  uint64_t message_count() const { return message_count_; }

 private:
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length, message_index_length, records_size;
    std::map<uint16_t, uint64_t> message_index_offsets;
  };
  void write_file(std::string_view bytes, bool data_section);
  void close_chunk();

  std::ostream& out_;
  int first_error_ = 0;  // errno of the first failed write, for finish()'s message
  size_t chunk_bytes_;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  std::vector<std::string> schema_records_, channel_records_;  // record contents, for the summary
  std::vector<uint32_t> sequence_;                              // per channel
  std::map<uint16_t, uint64_t> channel_message_counts_;
  uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  // The open chunk.
  std::string chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel → (log time, offset)
  std::vector<ChunkIndex> chunks_;
  bool finished_ = false;
};

}  // namespace recoil
