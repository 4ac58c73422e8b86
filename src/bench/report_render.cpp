// The report's two forms: Markdown (tables only) and one self-contained HTML page (tables and
// inline SVG plots), both printed from the same document model.
#include <sstream>

#include "bench/report_model.hpp"
#include "bench/svg_plot.hpp"

namespace ddpnav::report_detail {
namespace {

std::string md_cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else out += c;
  }
  return out;
}

}  // namespace

std::string render_markdown(const Document& doc) {
  std::ostringstream s;
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Kind::h1: s << "# " << b.text << "\n\n"; break;
      case Block::Kind::h2: s << "## " << b.text << "\n\n"; break;
      case Block::Kind::h3: s << "### " << b.text << "\n\n"; break;
      case Block::Kind::paragraph: s << b.text << "\n\n"; break;
      case Block::Kind::svg: break;  // plots are in the HTML page
      case Block::Kind::table: {
        s << "|";
        for (const auto& h : b.table.header) s << " " << md_cell(h) << " |";
        s << "\n|";
        for (std::size_t i = 0; i < b.table.header.size(); ++i) s << (i == 0 ? " --- |" : " ---: |");
        s << "\n";
        for (const auto& row : b.table.rows) {
          s << "|";
          for (const auto& c : row) s << " " << md_cell(c) << " |";
          s << "\n";
        }
        s << "\n";
        break;
      }
    }
  }
  return s.str();
}

std::string render_html(const Document& doc, const std::string& title) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << xml_escape(title) << "</title>\n"
    << "<style>\n"
       "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}\n"
       "table{border-collapse:collapse;margin:1em 0;font-size:13px}\n"
       "th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}\n"
       "th{background:#f0f0f0}\n"
       "td:first-child,th:first-child{text-align:left}\n"
       ".paper{color:#666;background:#f8f8f8;font-style:italic}\n"
       "figure{margin:1em 0}\n"
       "</style>\n</head>\n<body>\n";
  for (const auto& b : doc) {
    switch (b.kind) {
      case Block::Kind::h1: s << "<h1>" << xml_escape(b.text) << "</h1>\n"; break;
      case Block::Kind::h2: s << "<h2>" << xml_escape(b.text) << "</h2>\n"; break;
      case Block::Kind::h3: s << "<h3>" << xml_escape(b.text) << "</h3>\n"; break;
      case Block::Kind::paragraph: s << "<p>" << xml_escape(b.text) << "</p>\n"; break;
      case Block::Kind::svg: s << "<figure>" << b.text << "</figure>\n"; break;
      case Block::Kind::table: {
        s << "<table>\n<tr>";
        for (std::size_t i = 0; i < b.table.header.size(); ++i)
          s << (b.table.paper_columns.count(i) ? "<th class=\"paper\">" : "<th>") << xml_escape(b.table.header[i]) << "</th>";
        s << "</tr>\n";
        for (const auto& row : b.table.rows) {
          s << "<tr>";
          for (std::size_t i = 0; i < row.size(); ++i)
            s << (b.table.paper_columns.count(i) ? "<td class=\"paper\">" : "<td>") << xml_escape(row[i]) << "</td>";
          s << "</tr>\n";
        }
        s << "</table>\n";
        break;
      }
    }
  }
  s << "</body>\n</html>\n";
  return s.str();
}

}  // namespace ddpnav::report_detail
