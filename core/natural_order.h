#pragma once

#include <string>

namespace uwsfm {

// Name order with numbers compared by value: "img_9.png" before "img_10.png".
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace uwsfm
