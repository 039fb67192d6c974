#include "rotorlab/common/json.hpp"
#include "rotorlab/common/number_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

TEST(JsonWriter, NestsObjectsAndArrays) {
  rotorlab::json::Writer w;
  std::vector<double> y{0.5, -1.25};
  w.BeginObject().Key("rig").String("trms").Key("cycle").Unsigned(42).Key("y").Numbers(y).Key("ok").Bool(true).EndObject();
  EXPECT_EQ(w.str(), R"({"rig":"trms","cycle":42,"y":[0.5,-1.25],"ok":true})");
}

TEST(JsonWriter, EscapesAndMapsNonFiniteToNull) {
  rotorlab::json::Writer w;
  w.BeginArray().String("a\"b\\c\n").Number(std::nan("")).Number(INFINITY).EndArray();
  EXPECT_EQ(w.str(), R"(["a\"b\\c\n",null,null])");
}

TEST(JsonWriter, MatrixIsArrayOfRows) {
  rotorlab::json::Writer w;
  std::vector<double> m{1, 2, 3, 4, 5, 6};
  w.Matrix(m, 2, 3);
  EXPECT_EQ(w.str(), "[[1,2,3],[4,5,6]]");
}

TEST(JsonWriter, DoublesRoundTrip) {
  rotorlab::json::Writer w;
  const double x = 0.1 + 0.2;
  w.Number(x);
  EXPECT_EQ(std::stod(w.str()), x);
}

// The documented --json outputs print numbers as printf's %.17g does: the writer's faster
// std::to_chars must give the same bytes for every kind of double.
TEST(JsonWriter, NumbersAreTheBytesOfPercent17g) {
  std::mt19937_64 rng(24);
  std::vector<double> values{0.0, -0.0, 1.0, -1.0, 0.1, 1e-300, 5e-324, 1.7976931348623157e308, 123456789012345678.0, 1e16, 1e17, 1e-5, 1e-4, 0.5e-4,
                             2.0253728, 41.229999999999997, 1e21, 12345.678};
  for (int i = 0; i < 200000; ++i) {
    uint64_t bits = rng();
    double d;
    std::memcpy(&d, &bits, sizeof d);
    if (std::isfinite(d)) values.push_back(d);
    values.push_back(std::ldexp(static_cast<double>(rng() % 1000000) / 1000.0, static_cast<int>(rng() % 80) - 40));
  }
  size_t differ = 0;
  for (const double v : values) {
    rotorlab::json::Writer w;
    w.Number(v);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    if (w.str() != buf && ++differ < 5) ADD_FAILURE() << w.str() << " vs " << buf;
  }
  EXPECT_EQ(differ, 0U) << "of " << values.size();
  // ExactText (the same conversion, for CSV files) also for what JSON writes as null.
  for (const double v : {std::nan(""), -std::nan(""), HUGE_VAL, -HUGE_VAL, 0.1, -2.5e-310}) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    EXPECT_EQ(rotorlab::ExactText(v), buf);
  }
}
