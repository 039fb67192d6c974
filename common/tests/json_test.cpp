#include "rotorlab/common/json.hpp"

#include <gtest/gtest.h>

#include <cmath>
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
