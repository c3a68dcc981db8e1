#include "io/text_table.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "io/read_error.h"

namespace uniat::io {

std::vector<TableRow> ReadTable(const std::string& path) {
  RefuseFolder(path);
  std::ifstream in(path);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::vector<TableRow> rows;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    TableRow row;
    row.line = number;
    for (std::string f; fields >> f;) row.fields.push_back(f);
    if (!row.fields.empty()) rows.push_back(std::move(row));
  }
  if (in.bad()) throw ReadError(path, number, "read error");
  return rows;
}

double ParseNumber(const std::string& path, const TableRow& row, int field,
                   const std::string& column) {
  if (field >= static_cast<int>(row.fields.size())) {
    throw ReadError(path, row.line, "missing column '" + column + "'");
  }
  const std::string& text = row.fields[field];
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') {
    throw ReadError(path, row.line, "column '" + column + "': '" + text + "' is not a number");
  }
  // ERANGE also flags subnormal results, which are finite and kept.
  if (!std::isfinite(v)) {
    throw ReadError(path, row.line, "column '" + column + "': '" + text + "' is not finite");
  }
  return v;
}

std::vector<adjust::ObjectPoint> ReadPointTable(const std::string& path) {
  std::vector<int> lines;
  return ReadPointTable(path, &lines);
}

std::vector<adjust::ObjectPoint> ReadPointTable(const std::string& path, std::vector<int>* lines) {
  lines->clear();
  std::vector<adjust::ObjectPoint> points;
  std::set<std::string> ids;
  for (const TableRow& row : ReadTable(path)) {
    if (row.fields.size() < 4) {
      throw ReadError(path, row.line, "expected 'id X Y Z', got " +
                                          std::to_string(row.fields.size()) + " field(s)");
    }
    adjust::ObjectPoint p;
    p.id = row.fields[0];
    if (!ids.insert(p.id).second) throw ReadError(path, row.line, "duplicate point id '" + p.id + "'");
    p.Xbar = Eigen::Vector3d(ParseNumber(path, row, 1, "X"), ParseNumber(path, row, 2, "Y"),
                             ParseNumber(path, row, 3, "Z"));
    points.push_back(p);
    lines->push_back(row.line);
  }
  return points;
}

}  // namespace uniat::io
