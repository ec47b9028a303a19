// The minimal protobuf encoder against the byte sequences of the protobuf
// encoding guide (field 1 = 150 is 08 96 01, and so on), worked by hand.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "recoil/deploy/c_export.hpp"
#include "recoil/deploy/protobuf_writer.hpp"

namespace recoil::deploy {
namespace {

std::vector<uint8_t> bytes_of(const ProtoWriter& w) { return std::vector<uint8_t>(w.data().begin(), w.data().end()); }

TEST(ProtoWriter, VarintFieldIsKeyThenSevenBitGroupsLowFirst) {
  ProtoWriter w;
  w.varint(1, 150);  // key (1 << 3) | 0; 150 = 0b1'0010110 -> 0x96 0x01
  EXPECT_EQ(bytes_of(w), (std::vector<uint8_t>{0x08, 0x96, 0x01}));
}

TEST(ProtoWriter, NegativeInt64IsTenBytesOfTwosComplement) {
  ProtoWriter w;
  w.int64(2, -1);
  EXPECT_EQ(bytes_of(w), (std::vector<uint8_t>{0x10, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01}));
}

TEST(ProtoWriter, FieldNumbersAbove15TakeATwoByteKey) {
  ProtoWriter w;
  w.varint(20, 1);  // (20 << 3) | 0 = 160 -> 0xa0 0x01
  EXPECT_EQ(bytes_of(w), (std::vector<uint8_t>{0xa0, 0x01, 0x01}));
}

TEST(ProtoWriter, FloatIsWireType5LittleEndianIeee) {
  ProtoWriter w;
  w.float32(2, 1.0f);  // 1.0f = 0x3f800000
  EXPECT_EQ(bytes_of(w), (std::vector<uint8_t>{0x15, 0x00, 0x00, 0x80, 0x3f}));
}

TEST(ProtoWriter, BytesAndNestedMessagesAreLengthDelimited) {
  ProtoWriter text;
  text.bytes(2, "testing");
  EXPECT_EQ(bytes_of(text), (std::vector<uint8_t>{0x12, 0x07, 't', 'e', 's', 't', 'i', 'n', 'g'}));
  ProtoWriter inner, outer;
  inner.varint(1, 150);
  outer.message(3, inner);
  EXPECT_EQ(bytes_of(outer), (std::vector<uint8_t>{0x1a, 0x03, 0x08, 0x96, 0x01}));
}

TEST(ProtoWriter, LengthsPast127TakeAVarint) {
  ProtoWriter w;
  w.bytes(9, std::string(300, 'x'));  // 300 = 0b10'0101100 -> 0xac 0x02
  ASSERT_EQ(w.data().size(), 1u + 2u + 300u);
  EXPECT_EQ(bytes_of(w)[0], 0x4a);
  EXPECT_EQ(bytes_of(w)[1], 0xac);
  EXPECT_EQ(bytes_of(w)[2], 0x02);
}

TEST(CFloatLiteral, ReadsBackAsTheSameFloatAndIsAlwaysAFloatingConstant) {
  for (float v : {1.0f, -2.0f, 0.1f, 1e-5f, -3.4028235e38f, 1.17549435e-38f, 1e-40f, 0.0f, 123456789.0f}) {
    const std::string text = c_float_literal(v);
    ASSERT_EQ(text.back(), 'f') << text;
    EXPECT_NE(text.find_first_of(".e"), std::string::npos) << text;  // "1f" would not be C
    EXPECT_EQ(std::strtof(text.c_str(), nullptr), v) << text;
  }
  EXPECT_EQ(c_float_literal(1.0f), "1.0f");
  EXPECT_THROW(c_float_literal(INFINITY), ExportError);
}

}  // namespace
}  // namespace recoil::deploy
