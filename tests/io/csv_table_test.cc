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

// As LibreOffice or Excel save a CSV: text fields in quotes, commas and quotes inside them.
TEST(CsvTable, ReadsQuotedFieldsAsSpreadsheetsWriteThem) {
  const CsvTable table =
      CsvTable::Parse("\"image\",\"lat\",\"note\"\n\"dive 3/a, left.png\", \"54.5\" ,\"say \"\"hi\"\"\"\n\"\",1,x\n", "nav.csv");
  ASSERT_EQ(table.Rows().size(), 2u);
  EXPECT_EQ(table.Header(), (std::vector<std::string>{"image", "lat", "note"}));
  EXPECT_EQ(table.Text(table.Rows()[0], 0), "dive 3/a, left.png");
  EXPECT_DOUBLE_EQ(table.Number(table.Rows()[0], 1), 54.5);
  EXPECT_EQ(table.Text(table.Rows()[0], 2), "say \"hi\"");
  EXPECT_EQ(table.Text(table.Rows()[1], 0), "");
}

TEST(CsvTable, RefusesAQuotedFieldLeftOpenOrFollowedByText) {
  const auto message = [](const std::string& text) {
    try {
      CsvTable::Parse(text, "nav.csv");
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("image,lat\na.png,\"54.5\n"), "nav.csv:2:2: quoted field has no closing quote on its line");
  EXPECT_EQ(message("image,lat\n\"a\"b.png,54.5\n"), "nav.csv:2:1: text after the closing quote of a quoted field");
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
