// rotorlab's MCAP writer and reader: every message back, in each compression, across chunks; the
// CRCs found wrong when a byte changes; a truncated file refused; the State table. The files read
// by the format's own reader (@mcap/core): tests/support/mcap.sh.
#include "rotorlab/mcap/mcap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rotorlab/mcap/state_table.hpp"

namespace rotorlab::mcap {
namespace {

std::string TempPath(const std::string& name) { return std::filesystem::temp_directory_path() / ("rotorlab-mcap-" + std::to_string(getpid()) + "-" + name); }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Spit(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

std::string StateJson(int k) {
  char buf[256];
  std::snprintf(buf, sizeof buf, R"({"rig":"r","cycle":%d,"t":%.17g,"y":[%.17g,-0.5],"r":[0.2,0.3],"u":[1,%.17g],"controller":"%s"})", 10 * k, 0.01 * k, 0.1 * k / 3.0,
                -0.001 * k, k < 50 ? "pid" : "lqg");
  return buf;
}

TEST(Mcap, Crc32OfTheCheckString) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926U);
  EXPECT_EQ(Crc32("56789", Crc32("1234")), 0xCBF43926U) << "continued";
  EXPECT_EQ(Crc32(""), 0U);
}

TEST(Mcap, EveryMessageBackInEachCompressionAcrossChunks) {
  for (const Compression c : {Compression::kZstd, Compression::kLz4, Compression::kNone}) {
    const std::string path = TempPath(std::string("rt-") + (c == Compression::kNone ? "none" : CompressionName(c)) + ".mcap");
    {
      Writer w(path, {c, 2048, "", "rotorlab test"});
      const uint16_t schema = w.AddSchema("rotorlab.State", "jsonschema", R"({"type":"object"})");
      const uint16_t state = w.AddChannel(schema, "/r/state", "json", {{"outputs", "az[rad],el[rad]"}, {"inputs", "main[du],tail[du]"}});
      const uint16_t event = w.AddChannel(schema, "/r/event", "json");
      for (int k = 0; k < 100; ++k) {
        w.Write(state, static_cast<uint32_t>(k), static_cast<uint64_t>(k) * 10'000'000ULL, static_cast<uint64_t>(k) * 10'000'000ULL, StateJson(k));
        if (k % 25 == 0) w.Write(event, 0, static_cast<uint64_t>(k) * 10'000'000ULL, 0, R"({"kind":"swap"})");
      }
      EXPECT_EQ(w.messages(), 104U);
      w.Close();
    }
    ASSERT_TRUE(IsMcap(path));
    const File f = Read(path);
    EXPECT_EQ(f.library, "rotorlab test");
    EXPECT_GT(f.chunks, 3U) << "2 KiB chunks";
    ASSERT_EQ(f.schemas.size(), 1U);
    EXPECT_EQ(f.schemas.at(1).name, "rotorlab.State");
    ASSERT_EQ(f.channels.size(), 2U);
    EXPECT_EQ(f.channels.at(0).metadata.at("outputs"), "az[rad],el[rad]");
    ASSERT_EQ(f.messages.size(), 104U);
    int states = 0;
    for (const Message& m : f.messages) {
      if (m.channel_id != 0) continue;
      EXPECT_EQ(m.data, StateJson(states));
      EXPECT_EQ(m.sequence, static_cast<uint32_t>(states));
      EXPECT_EQ(m.log_time_ns, static_cast<uint64_t>(states) * 10'000'000ULL);
      ++states;
    }
    EXPECT_EQ(states, 100);

    const std::string csv = StateCsv(f);
    EXPECT_EQ(csv.substr(0, csv.find('\n')), "t[s],cycle,y_az[rad],y_el[rad],r_az[rad],r_el[rad],u_main[du],u_tail[du],controller");
    EXPECT_NE(csv.find("\n0.01,10,0.033333333333333333,-0.5,0.20000000000000001,0.29999999999999999,1,-0.001,pid\n"), std::string::npos) << csv.substr(0, 600);
    std::filesystem::remove(path);
  }
}

TEST(Mcap, ACorruptOrTruncatedFileIsRefusedWithWhere) {
  const std::string path = TempPath("corrupt.mcap");
  {
    Writer w(path, {Compression::kNone, 1 << 20, "", "rotorlab"});
    const uint16_t ch = w.AddChannel(0, "/r/state", "json");
    for (int k = 0; k < 10; ++k) w.Write(ch, 0, static_cast<uint64_t>(k), static_cast<uint64_t>(k), StateJson(k));
  }  // closed by the destructor
  const std::string good = Slurp(path);
  EXPECT_EQ(Read(path).messages.size(), 10U);
  std::string bad = good;
  const size_t at = bad.find("\"controller\":\"pid\"");
  ASSERT_NE(at, std::string::npos);
  bad[at + 15] = 'X';  // inside the (uncompressed) chunk
  Spit(path, bad);
  try {
    (void)Read(path);
    FAIL() << "a changed byte was not found";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  Spit(path, good.substr(0, good.size() / 2));
  try {
    (void)Read(path);
    FAIL() << "a truncated file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  Spit(path, "not an mcap file at all, just text");
  EXPECT_FALSE(IsMcap(path));
  EXPECT_THROW((void)Read(path), std::runtime_error);
  std::filesystem::remove(path);
  EXPECT_FALSE(ParseCompression("gzip"));
  EXPECT_EQ(ParseCompression("lz4"), Compression::kLz4);
}

TEST(Mcap, TheStateTableHasTheTrueOutputsOfAnExperiment) {
  const std::string path = TempPath("truth.mcap");
  {
    Writer w(path, {});
    const uint16_t state = w.AddChannel(0, "/r/state", "json", {{"outputs", "az,el"}, {"inputs", "main,tail"}});
    const uint16_t truth = w.AddChannel(0, "/r/true_output", "json");
    w.Write(state, 0, 0, 0, StateJson(1));
    w.Write(truth, 0, 0, 0, R"({"cycle":10,"t":0.01,"y":[0.25,-0.5]})");
  }
  const std::string csv = StateCsv(Read(path), "r");
  EXPECT_EQ(csv, "t[s],cycle,y_az,y_el,r_az,r_el,u_main,u_tail,controller,y_true_az,y_true_el\n"
                 "0.01,10,0.033333333333333333,-0.5,0.20000000000000001,0.29999999999999999,1,-0.001,pid,0.25,-0.5\n");
  EXPECT_THROW((void)StateCsv(Read(path), "other"), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rotorlab::mcap
