#include "io/csv_table.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace uwsfm {
namespace {

TEST(CsvTable, ToleratesBomCrlfBlankLinesSpacesAndCase) {
  const CsvTable table = CsvTable::Parse("\xEF\xBB\xBFImage , Lat,lon\r\n\r\n a.png, 1.5 ,2\r\n\nb.png,3,4\r\n", "nav.csv");
  ASSERT_EQ(table.Rows().size(), 2u);
  EXPECT_EQ(table.Header(), (std::vector<std::string>{"image", "lat", "lon"}));
  EXPECT_EQ(*table.FindColumn("LAT"), 1);
  EXPECT_EQ(table.Text(table.Rows()[0], 0), "a.png");
  EXPECT_DOUBLE_EQ(table.Number(table.Rows()[0], 1), 1.5);
  EXPECT_EQ(table.Rows()[1].line, 5);
}

TEST(CsvTable, ErrorsNameFileLineColumnAndField) {
  const CsvTable table = CsvTable::Parse("image,lat\na.png,1\nb.png,nan\nc.png,x1\nd.png,\n", "nav.csv");
  EXPECT_NO_THROW(table.Number(table.Rows()[0], 1));
  const auto message = [&](int row) {
    try {
      table.Number(table.Rows()[row], 1);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(1), "nav.csv:3:2: field 'lat' is not a finite number: 'nan'");
  EXPECT_EQ(message(2), "nav.csv:4:2: field 'lat' is not a finite number: 'x1'");
  EXPECT_EQ(message(3), "nav.csv:5:2: field 'lat' is empty");
  EXPECT_THROW(table.RequireColumn("depth"), InputError);
}

TEST(CsvTable, RejectsRaggedRowsEmptyFilesAndDuplicateColumns) {
  EXPECT_THROW(CsvTable::Parse("a,b\n1,2,3\n", "f.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse("\n\n", "f.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse("a,A\n1,2\n", "f.csv"), InputError);
  EXPECT_THROW(CsvTable::Read("/nonexistent/nav.csv"), InputError);
}

TEST(ParseFiniteDouble, AcceptsOnlyWholeFiniteNumbers) {
  EXPECT_EQ(*ParseFiniteDouble("-12.5e-1"), -1.25);
  EXPECT_EQ(*ParseFiniteDouble("+3"), 3);
  EXPECT_FALSE(ParseFiniteDouble("inf"));
  EXPECT_FALSE(ParseFiniteDouble("1.0abc"));
  EXPECT_FALSE(ParseFiniteDouble(""));
}

}  // namespace
}  // namespace uwsfm
