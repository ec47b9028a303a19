#include "recoil/core/mcap_writer.hpp"

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace recoil {

namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const std::array<uint32_t, 256>& crc_table() {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  return table;
}

// Little-endian field writers.
void u8(std::string& b, uint8_t v) { b += static_cast<char>(v); }
void u16(std::string& b, uint16_t v) {
  for (int i = 0; i < 2; ++i) b += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void u32(std::string& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void u64(std::string& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void str(std::string& b, std::string_view s) {
  if (s.size() > UINT32_MAX) throw std::length_error("mcap: string over 4 GiB");
  u32(b, static_cast<uint32_t>(s.size()));
  b += s;
}
// A length-prefixed block whose content is built by `fill`.
template <class F>
void prefixed32(std::string& b, F fill) {
  std::string content;
  fill(content);
  str(b, content);
}

std::string record(uint8_t opcode, std::string_view content) {
  std::string r;
  r.reserve(9 + content.size());
  u8(r, opcode);
  u64(r, content.size());
  r += content;
  return r;
}

}  // namespace

uint32_t crc32_update(uint32_t crc, const void* data, size_t size) {
  const auto& table = crc_table();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

McapWriter::McapWriter(std::ostream& out, std::string_view profile, std::string_view library, size_t chunk_bytes)
    : out_(out), chunk_bytes_(chunk_bytes) {
  write_file(std::string_view(kMagic, sizeof kMagic), true);
  std::string header;
  str(header, profile);
  str(header, library);
  write_file(record(kHeader, header), true);
}

void McapWriter::write_file(std::string_view bytes, bool data_section) {
  errno = 0;
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_ && first_error_ == 0) first_error_ = errno ? errno : EIO;
  offset_ += bytes.size();
  if (data_section) data_crc_ = crc32_update(data_crc_, bytes.data(), bytes.size());
}

uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  if (schema_records_.size() >= UINT16_MAX) throw std::length_error("mcap: more than 65535 schemas");
  const uint16_t id = static_cast<uint16_t>(schema_records_.size() + 1);
  std::string content;
  u16(content, id);
  str(content, name);
  str(content, encoding);
  str(content, data);
  chunk_ += record(kSchema, content);
  schema_records_.push_back(std::move(content));
  return id;
}

uint16_t McapWriter::add_channel(uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (channel_records_.size() >= UINT16_MAX) throw std::length_error("mcap: more than 65535 channels");
  if (schema_id > schema_records_.size()) throw std::invalid_argument("mcap: no schema " + std::to_string(schema_id));
  // Channel ids count from 1 too, so that 0 never names one.
  const uint16_t id = static_cast<uint16_t>(channel_records_.size() + 1);
  std::string content;
  u16(content, id);
  u16(content, schema_id);
  str(content, topic);
  str(content, message_encoding);
  prefixed32(content, [&](std::string& m) {
    for (const auto& [key, value] : metadata) {
      str(m, key);
      str(m, value);
    }
  });
  chunk_ += record(kChannel, content);
  channel_records_.push_back(std::move(content));
  sequence_.push_back(0);
  return id;
}

void McapWriter::write_message(uint16_t channel_id, uint64_t log_time_ns, std::string_view data) {
  if (channel_id == 0 || channel_id > channel_records_.size())
    throw std::invalid_argument("mcap: no channel " + std::to_string(channel_id));
  std::string content;
  content.reserve(22 + data.size());
  u16(content, channel_id);
  u32(content, sequence_[channel_id - 1]++);
  u64(content, log_time_ns);
  u64(content, log_time_ns);
  content += data;
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(kMessage, content);
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = log_time_ns;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (message_count_ == 0) start_time_ = end_time_ = log_time_ns;
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  ++message_count_;
  ++channel_message_counts_[channel_id];
  if (chunk_.size() >= chunk_bytes_) close_chunk();
}

void McapWriter::close_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex index{};
  index.start_time = chunk_has_messages_ ? chunk_start_ : 0;
  index.end_time = chunk_has_messages_ ? chunk_end_ : 0;
  index.offset = offset_;
  index.records_size = chunk_.size();
  std::string content;
  u64(content, index.start_time);
  u64(content, index.end_time);
  u64(content, chunk_.size());                // uncompressed size
  u32(content, crc32(chunk_));                // uncompressed CRC
  str(content, "");                           // no compression
  u64(content, chunk_.size());
  content += chunk_;
  const std::string chunk_record = record(kChunk, content);
  index.length = chunk_record.size();
  write_file(chunk_record, true);
  // One Message Index record per channel with messages in the chunk.
  const uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string m;
    u16(m, channel);
    prefixed32(m, [&](std::string& a) {
      for (const auto& [time, at] : entries) {
        u64(a, time);
        u64(a, at);
      }
    });
    index.message_index_offsets[channel] = offset_;
    write_file(record(kMessageIndex, m), true);
  }
  index.message_index_length = offset_ - indexes_start;
  chunks_.push_back(index);
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::finish() {
  if (finished_) return;
  finished_ = true;
  close_chunk();
  std::string data_end;
  u32(data_end, data_crc_);
  write_file(record(kDataEnd, data_end), false);

  // Summary section, grouped by opcode; the footer's CRC covers it from here.
  const uint64_t summary_start = offset_;
  uint32_t summary_crc = 0;
  struct Group {
    uint8_t opcode;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  auto summary_write = [&](std::string_view bytes) {
    summary_crc = crc32_update(summary_crc, bytes.data(), bytes.size());
    write_file(bytes, false);
  };
  auto group = [&](uint8_t opcode, const std::vector<std::string>& contents) {
    if (contents.empty()) return;
    const uint64_t start = offset_;
    for (const auto& c : contents) summary_write(record(opcode, c));
    groups.push_back({opcode, start, offset_ - start});
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  std::vector<std::string> chunk_indexes;
  for (const ChunkIndex& c : chunks_) {
    std::string r;
    u64(r, c.start_time);
    u64(r, c.end_time);
    u64(r, c.offset);
    u64(r, c.length);
    prefixed32(r, [&](std::string& m) {
      for (const auto& [channel, at] : c.message_index_offsets) {
        u16(m, channel);
        u64(m, at);
      }
    });
    u64(r, c.message_index_length);
    str(r, "");
    u64(r, c.records_size);  // compressed size: the same, uncompressed
    u64(r, c.records_size);
    chunk_indexes.push_back(std::move(r));
  }
  group(kChunkIndex, chunk_indexes);
  std::string statistics;
  u64(statistics, message_count_);
  u16(statistics, static_cast<uint16_t>(schema_records_.size()));
  u32(statistics, static_cast<uint32_t>(channel_records_.size()));
  u32(statistics, 0);  // attachments
  u32(statistics, 0);  // metadata
  u32(statistics, static_cast<uint32_t>(chunks_.size()));
  u64(statistics, start_time_);
  u64(statistics, end_time_);
  prefixed32(statistics, [&](std::string& m) {
    for (const auto& [channel, count] : channel_message_counts_) {
      u16(m, channel);
      u64(m, count);
    }
  });
  group(kStatistics, {statistics});

  const uint64_t summary_offset_start = offset_;
  for (const Group& g : groups) {
    std::string r;
    u8(r, g.opcode);
    u64(r, g.start);
    u64(r, g.length);
    summary_write(record(kSummaryOffset, r));
  }
  // Footer: opcode, length and the two offsets are under the CRC, the CRC itself is not.
  std::string footer_prefix;
  u8(footer_prefix, kFooter);
  u64(footer_prefix, 8 + 8 + 4);
  u64(footer_prefix, summary_start);
  u64(footer_prefix, summary_offset_start);
  summary_crc = crc32_update(summary_crc, footer_prefix.data(), footer_prefix.size());
  std::string footer = footer_prefix;
  u32(footer, summary_crc);
  write_file(footer, false);
  write_file(std::string_view(kMagic, sizeof kMagic), false);
  errno = 0;
  out_.flush();
  if (!out_ && first_error_ == 0) first_error_ = errno ? errno : EIO;
  // The stream's own errno (a full disk, a file-size limit): the caller adds the file's name.
  if (!out_) throw std::runtime_error(std::string("mcap: write failed: ") + std::strerror(first_error_));
}

}  // namespace recoil
