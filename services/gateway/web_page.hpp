// The viewer page (web/index.html), compiled in by embed.cmake.
#pragma once
#include <string_view>
namespace pitsense::gateway {
extern const std::string_view kIndexHtml;
}
