#include "report/report_writer.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/temp_files.h"

namespace snaprom::report {

namespace fs = std::filesystem;

namespace {
std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else
      o += c;
  }
  return o;
}

// Minimal inline Markdown for HTML: **bold** and `code`.
std::string inlineMd(const std::string& s) {
  std::string e = htmlEscape(s), o;
  bool bold = false, code = false;
  for (std::size_t i = 0; i < e.size(); ++i) {
    if (!code && e.compare(i, 2, "**") == 0) {
      o += bold ? "</b>" : "<b>";
      bold = !bold;
      ++i;
    } else if (e[i] == '`') {
      o += code ? "</code>" : "<code>";
      code = !code;
    } else {
      o += e[i];
    }
  }
  if (bold) o += "</b>";
  if (code) o += "</code>";
  return o;
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}
}  // namespace

std::string formatNumber(double v, int digits) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  if (v != 0 && (std::abs(v) >= 1e6 || std::abs(v) < 1e-4)) {
    std::snprintf(b, sizeof b, "%.*e", std::max(0, digits - 1), v);
  } else {
    const int mag = v == 0 ? 0 : static_cast<int>(std::floor(std::log10(std::abs(v))));
    std::snprintf(b, sizeof b, "%.*f", std::max(0, digits - 1 - mag), v);
  }
  return b;
}

void writeFileAtomic(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  const TempFileGuard guard(tmp.string());  // removed on SIGINT / SIGTERM too
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw FileError(path.string(), "", "cannot create file (does the folder exist?)");
    out << content;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw FileError(path.string(), "", "write failed");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw FileError(path.string(), "", "cannot rename temporary file into place");
  }
}

void Report::heading(const std::string& text, int level) {
  blocks_.push_back({Kind::heading, level, text, {}, 0});
}
void Report::paragraph(const std::string& t) {
  blocks_.push_back({Kind::paragraph, 0, t, {}, 0});
}
void Report::bullets(const std::vector<std::string>& items) {
  blocks_.push_back({Kind::bullets, 0, "", items, 0});
}
void Report::table(Table t) {
  tables_.push_back(std::move(t));
  blocks_.push_back({Kind::table, 0, "", {}, tables_.size() - 1});
}
void Report::figure(Figure f) {
  figures_.push_back(std::move(f));
  blocks_.push_back({Kind::figure, 0, "", {}, figures_.size() - 1});
}

void prepareFolder(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw FileError(dir.string(), "", "exists and is not a folder");
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir, ec))
    throw FileError(dir.string(), "",
                    "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
}

void checkFolderPath(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw FileError(dir.string(), "", "exists and is not a folder");
    return;
  }
  while (p.has_parent_path() && p != p.parent_path()) {
    p = p.parent_path();
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec))
        throw FileError(dir.string(), "", "cannot create the folder: '" + p.string() + "' is not a folder");
      return;
    }
  }
}

void Report::write(const fs::path& dir) const {
  prepareFolder(dir);

  std::ostringstream md, html;
  md << "# " << title_ << "\n\n";
  html << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << htmlEscape(title_)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 "
          "1em;color:#222}"
          "table{border-collapse:collapse;margin:1em 0;font-size:13px}td,th{border:1px solid "
          "#bbb;padding:3px 6px;"
          "text-align:right}th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}"
          "figure{margin:1.5em "
          "0}figcaption{font-size:13px;color:#555}caption{caption-side:top;text-align:left;"
          "font-size:13px;color:#555;padding-bottom:4px}"
          "div.table{max-width:100%;overflow-x:auto}"
          "svg{max-width:100%;height:auto}</style></head><body>\n<h1>"
       << htmlEscape(title_) << "</h1>\n";
  for (const auto& b : blocks_) {
    switch (b.kind) {
      case Kind::heading:
        md << std::string(b.level, '#') << " " << b.text << "\n\n";
        html << "<h" << b.level << ">" << inlineMd(b.text) << "</h" << b.level << ">\n";
        break;
      case Kind::paragraph:
        md << b.text << "\n\n";
        html << "<p>" << inlineMd(b.text) << "</p>\n";
        break;
      case Kind::bullets:
        html << "<ul>\n";
        for (const auto& i : b.items) {
          md << "* " << i << "\n";
          html << "<li>" << inlineMd(i) << "</li>\n";
        }
        md << "\n";
        html << "</ul>\n";
        break;
      case Kind::table: {
        const Table& t = tables_[b.index];
        std::ostringstream csv;
        for (std::size_t c = 0; c < t.header.size(); ++c) csv << (c ? "," : "") << csvCell(t.header[c]);
        csv << "\n";
        for (const auto& r : t.rows) {
          for (std::size_t c = 0; c < r.size(); ++c) csv << (c ? "," : "") << csvCell(r[c]);
          csv << "\n";
        }
        writeFileAtomic(dir / (t.name + ".csv"), csv.str());
        if (!t.caption.empty()) md << "*" << t.caption << "* (`" << t.name << ".csv`)\n\n";
        md << "|";
        for (const auto& h : t.header) md << " " << h << " |";
        md << "\n|";
        for (std::size_t c = 0; c < t.header.size(); ++c) md << (c ? " ---: |" : " --- |");
        md << "\n";
        for (const auto& r : t.rows) {
          md << "|";
          for (const auto& v : r) md << " " << v << " |";
          md << "\n";
        }
        md << "\n";
        // Long headers wrap (CSS above); a table that cannot fit even so scrolls in its own box, the
        // page never does.
        html << "<div class=\"table\"><table><caption>" << inlineMd(t.caption) << "</caption><tr>";
        // Headers may break after a '/' (case names like sweeps/ramp_prbs have no spaces).
        for (const auto& h : t.header) {
          std::string e = htmlEscape(h);
          for (std::size_t p = e.find('/'); p != std::string::npos; p = e.find('/', p + 6))
            e.insert(p + 1, "<wbr>");
          html << "<th>" << e << "</th>";
        }
        html << "</tr>\n";
        for (const auto& r : t.rows) {
          html << "<tr>";
          for (const auto& v : r) html << "<td>" << htmlEscape(v) << "</td>";
          html << "</tr>\n";
        }
        html << "</table></div>\n";
        break;
      }
      case Kind::figure: {
        const Figure& f = figures_[b.index];
        writeFileAtomic(dir / (f.name + ".svg"), f.svg);
        md << "![" << f.caption << "](" << f.name << ".svg)\n\n*" << f.caption << "*\n\n";
        // Inline SVG keeps the HTML self-contained; the id of each clipPath must be unique.
        std::string svg = f.svg;
        const std::string from = "plotarea", to = "plotarea_" + f.name;
        for (std::size_t p = svg.find(from); p != std::string::npos; p = svg.find(from, p + to.size()))
          svg.replace(p, from.size(), to);
        html << "<figure>" << svg << "<figcaption>" << inlineMd(f.caption) << "</figcaption></figure>\n";
        break;
      }
    }
  }
  html << "</body></html>\n";
  writeFileAtomic(dir / "report.md", md.str());
  writeFileAtomic(dir / "report.html", html.str());
}

}  // namespace snaprom::report
