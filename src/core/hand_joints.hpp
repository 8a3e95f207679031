#pragma once
#include <array>

namespace sh {

// 21 hand joints in the STB order (0 palm centre; 1-4 little MCP..tip; 5-8 ring;
// 9-12 middle; 13-16 index; 17-20 thumb), millimetres in the left camera's frame.
using HandJoints = std::array<std::array<float, 3>, 21>;

}  // namespace sh
