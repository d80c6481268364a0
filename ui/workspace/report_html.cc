// index.html of a report: one page, no script and nothing fetched from anywhere, readable on a
// laptop screen and printable (each section starts on a new page, pictures fit the width).

#include <cstdio>
#include <sstream>

#include "io/atomic_file.h"
#include "ui/workspace/report.h"

namespace semap::ui::report {
namespace fs = std::filesystem;

namespace {

std::string Escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Hex(const Rgb& c) {
  char text[8];
  std::snprintf(text, sizeof(text), "#%02x%02x%02x", c[0], c[1], c[2]);
  return text;
}

constexpr const char* kStyle = R"css(
body { font-family: sans-serif; max-width: 1000px; margin: 1em auto; padding: 0 1em;
       color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { font-size: 1.3em; border-bottom: 1px solid #ccc; }
nav a { margin-right: 1em; }
table.facts { border-collapse: collapse; margin: 0.5em 0 1em; }
table.facts td { padding: 2px 12px 2px 0; border-bottom: 1px solid #eee; }
table.facts td:last-child { text-align: right; font-variant-numeric: tabular-nums; }
figure { margin: 0.5em 0 1.5em; } figure img { max-width: 100%; border: 1px solid #ddd; }
.charts { display: grid; grid-template-columns: 1fr 1fr; gap: 0 16px; }
.charts figure { margin: 0.5em 0; }
@media (max-width: 800px) { .charts { grid-template-columns: 1fr; } }
figcaption { font-size: 0.9em; color: #555; }
.legend span { display: inline-block; margin: 0 10px 4px 0; font-size: 0.9em; }
.legend i { display: inline-block; width: 12px; height: 12px; margin-right: 4px;
            vertical-align: middle; border: 1px solid #999; }
.note { color: #555; font-style: italic; }
@media print { section + section { page-break-before: always; } nav { display: none; }
               body { max-width: none; } }
)css";

// A picture with its caption below (none when empty); `alt` names it for readers without images.
void Figure(std::ostringstream& html, const std::string& file, const std::string& caption,
            const std::string& alt = "") {
  html << "<figure><img src=\"" << Escape(file) << "\" alt=\""
       << Escape(alt.empty() ? caption : alt) << "\">";
  if (!caption.empty()) html << "<figcaption>" << Escape(caption) << "</figcaption>";
  html << "</figure>\n";
}

}  // namespace

void WriteReportHtml(const Report& report, const fs::path& out_dir) {
  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
       << "<title>" << Escape(report.title) << "</title>\n<style>" << kStyle
       << "</style>\n</head>\n<body>\n<h1>" << Escape(report.title) << "</h1>\n<nav>";
  for (const Section& s : report.sections) {
    html << "<a href=\"#" << s.id << "\">" << Escape(s.title) << "</a>";
  }
  html << "</nav>\n";
  for (const Section& s : report.sections) {
    html << "<section id=\"" << s.id << "\">\n<h2>" << Escape(s.title) << "</h2>\n";
    if (!s.facts.empty()) {
      html << "<table class=\"facts\">\n";
      for (const auto& [name, value] : s.facts) {
        html << "<tr><td>" << Escape(name) << "</td><td>" << Escape(value) << "</td></tr>\n";
      }
      html << "</table>\n";
    }
    if (!s.note.empty()) html << "<p class=\"note\">" << Escape(s.note) << "</p>\n";
    if (!s.charts.empty()) {
      html << "<div class=\"charts\">\n";
      for (const Chart& c : s.charts) Figure(html, ChartFile(c), c.caption, c.title);
      html << "</div>\n";
    }
    if (s.pictures.size() > 1) html << "<div class=\"charts\">\n";  // side by side
    for (const Picture& p : s.pictures) Figure(html, p.file, p.caption);
    if (s.pictures.size() > 1) html << "</div>\n";
    for (const Shot& shot : s.shots) Figure(html, shot.file, shot.caption);
    if (!s.legend.empty()) {
      html << "<p class=\"legend\">";
      for (const Label& label : s.legend) {
        html << "<span><i style=\"background:" << Hex(label.color) << "\"></i>"
             << Escape(label.name) << "</span>";
      }
      html << "</p>\n";
    }
    html << "</section>\n";
  }
  html << "</body>\n</html>\n";
  WriteTextFileAtomically(out_dir / "index.html", html.str());
}

}  // namespace semap::ui::report
