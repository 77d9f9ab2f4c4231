#pragma once

#include <filesystem>

#include "io/workspace.h"

namespace uwsfm::testing {

// A small rendered survey (the `easy` preset, about 40 images at 320x240) taken through the
// whole of `uwsfm run` once per test binary build and shared by the tests, which only read it
// (a test that changes a workspace copies it first). Built under a file lock, so tests running
// in parallel processes wait for one build instead of racing.
const Workspace& RunSurvey();

// A copy of RunSurvey() in `directory`, for tests that change it.
Workspace CopyOfRunSurvey(const std::filesystem::path& directory);

}  // namespace uwsfm::testing
