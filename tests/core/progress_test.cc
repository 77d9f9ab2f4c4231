#include "core/progress.h"

#include <cstdio>
#include <thread>

#include <gtest/gtest.h>

namespace uwsfm {
namespace {

TEST(Progress, LineShowsCountRateAndEta) {
  std::FILE* sink = std::tmpfile();
  {
    // The stream must outlive the reporter, which prints its final line when destroyed.
    Progress progress("extract", 200, "images", 5.0, sink);
    progress.Advance(50);
    const std::string line = progress.Line();
    EXPECT_NE(line.find("[extract] 50/200 images (25.0%)"), std::string::npos) << line;
    EXPECT_NE(line.find("/s, ETA "), std::string::npos) << line;
  }
  std::fclose(sink);
}

// Slower than one a second, the line gives the time each instead of a rate of "0.0/s".
TEST(Progress, LineGivesTheTimeEachOfSlowWork) {
  std::FILE* sink = std::tmpfile();
  {
    Progress progress("dense depth maps", 56, "images", 5.0, sink);
    progress.Advance();
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
    const std::string line = progress.Line();
    EXPECT_NE(line.find("[dense depth maps] 1/56 images (1.8%), 1."), std::string::npos) << line;
    EXPECT_NE(line.find(" s each, ETA 1m"), std::string::npos) << line;
  }
  std::fclose(sink);
}

TEST(Progress, PrintsFinalLineToAFileAndCountsFromThreads) {
  std::FILE* sink = std::tmpfile();
  {
    Progress progress("match", 4000, "pairs", 0.0, sink);
    std::thread a([&] { for (int i = 0; i < 2000; ++i) progress.Advance(); });
    std::thread b([&] { for (int i = 0; i < 2000; ++i) progress.Advance(); });
    a.join();
    b.join();
    EXPECT_EQ(progress.Done(), 4000u);
  }
  std::rewind(sink);
  std::string text;
  char buffer[4096];
  for (std::size_t size; (size = std::fread(buffer, 1, sizeof(buffer), sink)) > 0;) text.append(buffer, size);
  EXPECT_NE(text.find("[match] 4000/4000 pairs (100.0%)"), std::string::npos);
  EXPECT_EQ(text.find('\r'), std::string::npos);  // not a terminal: whole lines only
  std::fclose(sink);
}

TEST(Progress, FormatDuration) {
  EXPECT_EQ(FormatDuration(12.34), "12.3s");
  EXPECT_EQ(FormatDuration(185), "3m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
}

}  // namespace
}  // namespace uwsfm
