#include <gtest/gtest.h>

#include <regex>

#include "pipeline/report_stage.h"
#include "tests/pipeline/pipeline_fixture.h"
#include "tests/test_utils.h"

namespace uwsfm {
namespace {

std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++count;
  return count;
}

TEST(Report, ThePageIsSelfContainedWithEverySection) {
  const Workspace& workspace = testing::RunSurvey();
  const std::string html = testing::ReadText(workspace.Reports() / "report.html");
  EXPECT_EQ(Count(html, "<svg "), 5u);  // trajectory, view graph, clusters, constraints, points
  for (const char* section : {"id=\"summary\"", "id=\"evaluation\"", "id=\"plots\"", "id=\"stages\"",
                              "ATE gt (m)", "<td>map</td>", "few pose-graph constraints"}) {
    EXPECT_NE(html.find(section), std::string::npos) << section;
  }
  // No reference leaves the page: only fragment links within it, and the dense DEM's relief in
  // it (found by hand: std::regex recurses per character, and the image is 100 kB of them).
  for (const std::string attribute : {"src=\"", "href=\""}) {
    for (std::size_t at = html.find(attribute); at != std::string::npos; at = html.find(attribute, at + 1)) {
      const std::string target = html.substr(at + attribute.size(), 80);
      EXPECT_TRUE(target.rfind('#', 0) == 0 || target.rfind("data:image/png;base64,", 0) == 0) << target;
    }
  }
  EXPECT_NE(html.find("<img src=\"data:image/png;base64,iVBORw0KGgo"), std::string::npos);  // a PNG
  const std::regex clip(R"(url\(#([^)]*)\))");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), clip);
       it != std::sregex_iterator(); ++it) {
    EXPECT_EQ(Count(html, "id=\"" + (*it)[1].str() + "\""), 1u) << "clip path " << (*it)[1].str();
  }
}

TEST(Report, HeadlessChromiumLoadsThePageWithNoBrokenReference) {
  const std::string chromium = testing::RunCommand("command -v chromium").output;
  if (chromium.empty()) UWSFM_SKIP_OR_FAIL("chromium not installed (scripts/test.sh installs it)");
  const Workspace& workspace = testing::RunSurvey();
  testing::TempDir profile;
  const std::string page = "file://" + std::filesystem::absolute(workspace.Reports() / "report.html").string();
  const testing::CommandResult dom = testing::RunCommand(
      "chromium --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=" + profile.path().string() +
      " --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom '" + page + "'");
  ASSERT_EQ(dom.exit_code, 0) << dom.output;
  EXPECT_NE(dom.output.find("uwsfm report"), std::string::npos);
  EXPECT_EQ(Count(dom.output, "<svg "), 5u);
  for (const char* broken : {"Failed to load resource", "ERR_FILE_NOT_FOUND", "net::ERR_", "Uncaught"}) {
    EXPECT_EQ(dom.output.find(broken), std::string::npos) << broken;
  }
  // And renders it: a screenshot with the plots in it (not a blank page).
  const std::filesystem::path shot = profile / "report.png";
  const testing::CommandResult screenshot = testing::RunCommand(
      "chromium --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=" + profile.path().string() +
      " --window-size=1200,2400 --screenshot=" + shot.string() + " '" + page + "' 2>&1");
  ASSERT_EQ(screenshot.exit_code, 0) << screenshot.output;
  EXPECT_GT(std::filesystem::file_size(shot), 50000u);
}

TEST(Report, AWorkspaceWithoutAModelIsRefusedByName) {
  testing::TempDir dir;
  EXPECT_NE(testing::InputErrorOf([&] { RunReport(Workspace{dir.path()}, {}); }).find("no model to report on"),
            std::string::npos);
}

}  // namespace
}  // namespace uwsfm
