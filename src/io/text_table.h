// Whitespace-separated text tables with '#' comments, as uniat's bulk files
// use (points `id X Y Z`, images `id camera X0 Y0 Z0 omega phi kappa`, ...).
// Every problem is a ReadError naming the file and line.

#ifndef UNIAT_IO_TEXT_TABLE_H_
#define UNIAT_IO_TEXT_TABLE_H_

#include <string>
#include <vector>

#include "adjust/block.h"

namespace uniat::io {

struct TableRow {
  int line = 0;                     // 1-based line number in the file
  std::vector<std::string> fields;  // the whitespace-separated fields
};

// All non-empty, non-comment rows of a file. Throws ReadError if it cannot
// be read.
std::vector<TableRow> ReadTable(const std::string& path);

// A finite number from a field; throws ReadError(path, row.line, ...) naming
// the column otherwise.
double ParseNumber(const std::string& path, const TableRow& row, int field,
                   const std::string& column);

// Object points `id X Y Z` (extra columns are ignored). Rejects duplicate
// ids, missing columns and NaN/inf coordinates.
std::vector<adjust::ObjectPoint> ReadPointTable(const std::string& path);
// The same with each point's line in the file (for later checks' messages).
std::vector<adjust::ObjectPoint> ReadPointTable(const std::string& path, std::vector<int>* lines);

}  // namespace uniat::io

#endif  // UNIAT_IO_TEXT_TABLE_H_
