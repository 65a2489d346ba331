#include "datasets/csv_reader.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "datasets/dataset_error.h"
#include "datasets/number_format.h"

namespace freedog {
namespace {

namespace fs = std::filesystem;

// A file in a fresh temporary folder, removed with the fixture.
class CsvReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("freedog_csv_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& text) {
    const fs::path path = dir_ / "x.csv";
    std::ofstream(path, std::ios::binary) << text;
    return path.string();
  }

  fs::path dir_;
};

TEST_F(CsvReaderTest, AcceptsSpacesAndCrLf) {
  CsvReader csv(Write("t_ns, a ,b\r\n5, 1.5 ,-2e-3\r\n"), "x.csv");
  ASSERT_EQ(csv.header().size(), 3u);
  EXPECT_EQ(csv.header()[1], "a");  // spaces around a column name are not part of it
  ASSERT_TRUE(csv.NextRow());
  EXPECT_EQ(csv.line(), 2);  // header is line 1
  EXPECT_EQ(csv.Int64(0), 5);
  EXPECT_EQ(csv.Double(1), 1.5);
  EXPECT_EQ(csv.Double(2), -2e-3);
  EXPECT_FALSE(csv.NextRow());
}

TEST_F(CsvReaderTest, ReportsLineAndColumnOfBadNumber) {
  CsvReader csv(Write("t_ns,a\n1,2\n3,4x\n"), "x.csv");
  ASSERT_TRUE(csv.NextRow());
  ASSERT_TRUE(csv.NextRow());
  try {
    csv.Double(1);
    FAIL() << "'4x' must not parse: trailing junk is rejected";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), "x.csv");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "a");
  }
}

TEST_F(CsvReaderTest, RejectsEmptyLineAndDuplicateColumn) {
  {
    CsvReader csv(Write("t_ns,a\n1,2\n\n3,4\n"), "x.csv");
    ASSERT_TRUE(csv.NextRow());
    EXPECT_THROW(csv.NextRow(), DatasetError);  // line 3 is empty: a truncated file
  }
  EXPECT_THROW(CsvReader(Write("t_ns,a,a\n"), "x.csv"), DatasetError);
  EXPECT_THROW(CsvReader(Write(""), "x.csv"), DatasetError);  // no header at all
}

TEST(NumberFormatTest, DoublesRoundTripBitExactly) {
  // Values whose shortest decimal form needs all 17 digits, plus extremes.
  for (double v :
       {0.1, 1.0 / 3.0, -2.718281828459045, 1e-310, 1.7976931348623157e308, 5e-324, 123456789.123456789}) {
    double back = 0.0;
    ASSERT_TRUE(ParseDouble(FormatDouble(v), &back));
    EXPECT_EQ(std::memcmp(&v, &back, sizeof(v)), 0) << FormatDouble(v);
  }
  double v = 0.0;
  EXPECT_FALSE(ParseFiniteDouble("nan", &v));
  EXPECT_FALSE(ParseFiniteDouble("inf", &v));
  EXPECT_FALSE(ParseDouble(" 1", &v));  // the CSV reader trims; the parser itself does not
  int64_t i = 0;
  EXPECT_FALSE(ParseInt64("1.0", &i));
  EXPECT_TRUE(ParseInt64("-9223372036854775808", &i));
}

}  // namespace
}  // namespace freedog
