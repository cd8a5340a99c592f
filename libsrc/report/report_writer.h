#pragma once
// A report folder: report.md + report.html (self-contained: SVG figures inlined) + one CSV per
// table + one SVG per figure. The same cell strings go to the Markdown, HTML and CSV, so the numbers
// in the tables equal the numbers in the CSV files. Every file is written atomically.
#include <filesystem>
#include <string>
#include <vector>

namespace snaprom::report {

struct Table {
  std::string name;  // file stem of the CSV, e.g. "s2_errors"
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct Figure {
  std::string name;  // file stem of the SVG
  std::string caption;
  std::string svg;  // the SVG document
};

class Report {
 public:
  explicit Report(std::string title) : title_(std::move(title)) {}
  void heading(const std::string& text, int level = 2);
  void paragraph(const std::string& markdown_text);  // plain text with **bold** allowed
  void bullets(const std::vector<std::string>& items);
  void table(Table t);
  void figure(Figure f);

  // Writes into `dir` (created if missing; its parent must exist). Throws FileError.
  void write(const std::filesystem::path& dir) const;

  const std::vector<Table>& tables() const { return tables_; }
  const std::vector<Figure>& figures() const { return figures_; }

 private:
  enum class Kind { heading, paragraph, bullets, table, figure };
  struct Block {
    Kind kind;
    int level = 0;
    std::string text;
    std::vector<std::string> items;
    std::size_t index = 0;
  };
  std::string title_;
  std::vector<Block> blocks_;
  std::vector<Table> tables_;
  std::vector<Figure> figures_;
};

// Formats a number for tables: fixed with `digits` significant digits (e.g. 3 → "12.3", "0.0123").
std::string formatNumber(double v, int digits = 4);

// Writes `content` to `path` atomically (temporary file in the same folder, then rename).
void writeFileAtomic(const std::filesystem::path& path, const std::string& content);

// Creates the output folder `dir` with its parents ("out/", "a/b/c" and "." are fine); FileError
// when it exists as something else or cannot be created.
void prepareFolder(const std::filesystem::path& dir);
// The same checks without creating anything (commands call it before their work, so a bad output
// path fails at once and a failed run leaves no empty folder): `dir` is a folder or does not exist,
// and its nearest existing ancestor is a folder.
void checkFolderPath(const std::filesystem::path& dir);

}  // namespace snaprom::report
