#pragma once

// Text inside the SVG plots of proto's reports (benchmark_report.cpp, robustness_report.cpp).

#include <string>

namespace uamp::proto::detail {

/// `text` with '&', '<' and '>' escaped for SVG text content.
inline std::string SvgEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else
      out += c;
  }
  return out;
}

}  // namespace uamp::proto::detail
