#include "io/colmap_binary.h"

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <stdlib.h>

#include "io/atomic_file.h"
#include "io/colmap.h"
#include "io/read_error.h"

namespace uniat::io {
namespace {

namespace fs = std::filesystem;

static_assert(sizeof(double) == 8, "COLMAP's binary files hold IEEE doubles");

constexpr uint64_t kNoPoint = UINT64_MAX;
const char* const kFiles[3] = {"cameras", "images", "points3D"};

// COLMAP's camera model ids with their names and parameter counts.
struct BinaryModel {
  int id;
  const char* name;
  int num_params;
};
constexpr BinaryModel kBinaryModels[] = {
    {0, "SIMPLE_PINHOLE", 3},         {1, "PINHOLE", 4},
    {2, "SIMPLE_RADIAL", 4},          {3, "RADIAL", 5},
    {4, "OPENCV", 8},                 {5, "OPENCV_FISHEYE", 8},
    {6, "FULL_OPENCV", 12},           {7, "FOV", 5},
    {8, "SIMPLE_RADIAL_FISHEYE", 4},  {9, "RADIAL_FISHEYE", 5},
    {10, "THIN_PRISM_FISHEYE", 12},   {11, "RAD_TAN_THIN_PRISM_FISHEYE", 16},
};

const BinaryModel* ModelById(int64_t id) {
  for (const BinaryModel& m : kBinaryModels) {
    if (m.id == id) return &m;
  }
  return nullptr;
}
const BinaryModel* ModelByName(const std::string& name) {
  for (const BinaryModel& m : kBinaryModels) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

std::string Join(const std::string& folder, const std::string& name) {
  return (fs::path(folder) / name).string();
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw ReadError(path, 0, "read error");
  return s.str();
}

// A cursor over a binary file; errors name the offset of the current record.
class Bytes {
 public:
  Bytes(std::string path, std::string data) : path_(std::move(path)), data_(std::move(data)) {}
  void BeginRecord() { record_ = pos_; }
  uint64_t record() const { return record_; }
  size_t remaining() const { return data_.size() - pos_; }
  template <typename T>
  T Get(const char* what) {
    if (remaining() < sizeof(T)) {
      Fail(std::string("truncated: the file ends inside ") + what + " (offset " +
           std::to_string(pos_) + ", " + std::to_string(remaining()) + " of " +
           std::to_string(sizeof(T)) + " bytes left)");
    }
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // A count of records of at least `min_bytes` each: no more than the rest
  // of the file can hold.
  uint64_t Count(const char* what, uint64_t min_bytes) {
    const uint64_t n = Get<uint64_t>(what);
    if (n > remaining() / min_bytes) {
      Fail(std::string(what) + " " + std::to_string(n) + " cannot fit in the " +
           std::to_string(remaining()) + " bytes left (truncated or corrupt)");
    }
    return n;
  }
  std::string CString(const char* what) {
    const size_t end = data_.find('\0', pos_);
    if (end == std::string::npos) Fail(std::string("truncated: ") + what + " has no terminating NUL");
    std::string s = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  void ExpectEnd() {
    BeginRecord();
    if (remaining() > 0) Fail(std::to_string(remaining()) + " bytes after the last record");
  }
  [[noreturn]] void Fail(const std::string& message) const { throw Error(record_, message); }
  ReadError Error(uint64_t offset, const std::string& message) const {
    // Offset 0 (a file's count) would read as "the whole file": said in words.
    if (offset > 0 && offset <= static_cast<uint64_t>(INT_MAX)) {
      return ReadError(path_, static_cast<int>(offset), message);
    }
    return ReadError(path_, 0, "offset " + std::to_string(offset) + ": " + message);
  }

 private:
  std::string path_, data_;
  size_t pos_ = 0;
  uint64_t record_ = 0;
};

std::string D(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// The text of one file with, per text line, the byte offset of the binary
// record it came from (0 for header lines).
struct Transcoded {
  std::string text;
  std::vector<uint64_t> offsets;  // offsets[line - 1]
  void Line(const std::string& s, uint64_t offset) {
    text += s + "\n";
    offsets.push_back(offset);
  }
};

Transcoded CamerasToText(Bytes* in) {
  Transcoded t;
  in->BeginRecord();
  const uint64_t n = in->Count("the number of cameras", 24);
  t.Line("# Camera list with one line of data per camera:", 0);
  t.Line("#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]", 0);
  t.Line("# Number of cameras: " + std::to_string(n), 0);
  for (uint64_t i = 0; i < n; ++i) {
    in->BeginRecord();
    const uint32_t id = in->Get<uint32_t>("CAMERA_ID");
    const int32_t model_id = in->Get<int32_t>("MODEL_ID");
    const BinaryModel* model = ModelById(model_id);
    if (model == nullptr) {
      in->Fail("camera " + std::to_string(id) + ": unknown camera model id " +
               std::to_string(model_id));
    }
    std::string line = std::to_string(id) + " " + model->name;
    line += " " + std::to_string(in->Get<uint64_t>("WIDTH"));
    line += " " + std::to_string(in->Get<uint64_t>("HEIGHT"));
    for (int k = 0; k < model->num_params; ++k) line += " " + D(in->Get<double>("PARAMS"));
    t.Line(line, in->record());
  }
  in->ExpectEnd();
  return t;
}

Transcoded ImagesToText(Bytes* in) {
  Transcoded t;
  in->BeginRecord();
  const uint64_t n = in->Count("the number of images", 4 + 56 + 4 + 1 + 8);
  t.Line("# Image list with two lines of data per image:", 0);
  t.Line("#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME", 0);
  t.Line("#   POINTS2D[] as (X, Y, POINT3D_ID)", 0);
  t.Line("# Number of images: " + std::to_string(n), 0);
  for (uint64_t i = 0; i < n; ++i) {
    in->BeginRecord();
    std::string line = std::to_string(in->Get<uint32_t>("IMAGE_ID"));
    for (int k = 0; k < 7; ++k) line += " " + D(in->Get<double>("QW QX QY QZ TX TY TZ"));
    line += " " + std::to_string(in->Get<uint32_t>("CAMERA_ID"));
    const std::string name = in->CString("NAME");
    if (name.empty() || name.find_first_of(" \t\r\n") != std::string::npos) {
      in->Fail("image NAME '" + name + "' is empty or has blanks (the text model cannot hold it)");
    }
    t.Line(line + " " + name, in->record());
    in->BeginRecord();
    const uint64_t m = in->Count("the number of POINTS2D", 24);
    std::string points;
    for (uint64_t k = 0; k < m; ++k) {
      const double x = in->Get<double>("POINTS2D X"), y = in->Get<double>("POINTS2D Y");
      const uint64_t id = in->Get<uint64_t>("POINT3D_ID");
      points += (k ? " " : "") + D(x) + " " + D(y) + " " + (id == kNoPoint ? "-1" : std::to_string(id));
    }
    t.Line(points, in->record());
  }
  in->ExpectEnd();
  return t;
}

Transcoded PointsToText(Bytes* in) {
  Transcoded t;
  in->BeginRecord();
  const uint64_t n = in->Count("the number of points", 8 + 24 + 3 + 8 + 8);
  t.Line("# 3D point list with one line of data per point:", 0);
  t.Line("#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)", 0);
  t.Line("# Number of points: " + std::to_string(n), 0);
  for (uint64_t i = 0; i < n; ++i) {
    in->BeginRecord();
    std::string line = std::to_string(in->Get<uint64_t>("POINT3D_ID"));
    for (int k = 0; k < 3; ++k) line += " " + D(in->Get<double>("X Y Z"));
    for (int k = 0; k < 3; ++k) line += " " + std::to_string(in->Get<uint8_t>("R G B"));
    line += " " + D(in->Get<double>("ERROR"));
    const uint64_t m = in->Count("the track length", 8);
    for (uint64_t k = 0; k < m; ++k) {
      line += " " + std::to_string(in->Get<uint32_t>("IMAGE_ID"));
      line += " " + std::to_string(in->Get<uint32_t>("POINT2D_IDX"));
    }
    t.Line(line, in->record());
  }
  in->ExpectEnd();
  return t;
}

// All three files of a binary model as text, with their offset maps.
std::vector<Transcoded> Transcode(const std::string& folder) {
  std::vector<Transcoded> out;
  Transcoded (*convert[3])(Bytes*) = {CamerasToText, ImagesToText, PointsToText};
  for (int f = 0; f < 3; ++f) {
    const std::string path = Join(folder, std::string(kFiles[f]) + ".bin");
    Bytes in(path, ReadBytes(path));
    out.push_back(convert[f](&in));
  }
  return out;
}

// --- text -> binary

class Out {
 public:
  template <typename T>
  void Put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    data_.append(b, sizeof(T));
  }
  void PutString(const std::string& s) { data_.append(s.c_str(), s.size() + 1); }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
};

struct TextLine {
  int number = 0;
  std::vector<std::string> fields;
  bool skip = false;  // blank or comment
};

std::vector<TextLine> TextLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::vector<TextLine> lines;
  std::string text;
  for (int n = 1; std::getline(in, text); ++n) {
    TextLine l;
    l.number = n;
    std::istringstream s(text);
    for (std::string f; s >> f;) l.fields.push_back(f);
    l.skip = l.fields.empty() || l.fields[0][0] == '#';
    lines.push_back(std::move(l));
  }
  return lines;
}

double ParseDouble(const std::string& path, int line, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') throw ReadError(path, line, "'" + text + "' is not a number");
  return v;
}

uint64_t ParseUint(const std::string& path, int line, const std::string& text, uint64_t max) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long v = std::strtoull(text.c_str(), &end, 10);
  if (text.empty() || text[0] == '-' || *end != '\0' || errno == ERANGE || v > max) {
    throw ReadError(path, line, "'" + text + "' is not an integer in [0, " + std::to_string(max) + "]");
  }
  return v;
}

std::string CamerasToBinary(const std::string& path) {
  std::vector<TextLine> rows;
  for (TextLine& l : TextLines(path)) {
    if (!l.skip) rows.push_back(std::move(l));
  }
  Out out;
  out.Put<uint64_t>(rows.size());
  for (const TextLine& l : rows) {
    const auto& f = l.fields;
    const BinaryModel* model = f.size() >= 2 ? ModelByName(f[1]) : nullptr;
    if (model == nullptr) throw ReadError(path, l.number, "expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]' with a COLMAP model");
    if (f.size() != 4u + model->num_params) {
      throw ReadError(path, l.number, std::string(model->name) + " takes " +
                                          std::to_string(model->num_params) + " parameters");
    }
    out.Put<uint32_t>(static_cast<uint32_t>(ParseUint(path, l.number, f[0], UINT32_MAX)));
    out.Put<int32_t>(model->id);
    out.Put<uint64_t>(ParseUint(path, l.number, f[2], UINT64_MAX));
    out.Put<uint64_t>(ParseUint(path, l.number, f[3], UINT64_MAX));
    for (size_t k = 4; k < f.size(); ++k) out.Put<double>(ParseDouble(path, l.number, f[k]));
  }
  return out.data();
}

std::string ImagesToBinary(const std::string& path) {
  const std::vector<TextLine> lines = TextLines(path);
  Out records;
  uint64_t n = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const TextLine& l = lines[i];
    if (l.skip) continue;
    const auto& f = l.fields;
    if (f.size() != 10) throw ReadError(path, l.number, "expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME'");
    if (i + 1 >= lines.size()) throw ReadError(path, l.number, "the POINTS2D line is missing");
    records.Put<uint32_t>(static_cast<uint32_t>(ParseUint(path, l.number, f[0], UINT32_MAX)));
    for (int k = 1; k <= 7; ++k) records.Put<double>(ParseDouble(path, l.number, f[k]));
    records.Put<uint32_t>(static_cast<uint32_t>(ParseUint(path, l.number, f[8], UINT32_MAX)));
    records.PutString(f[9]);
    const TextLine& p = lines[++i];
    if (p.fields.size() % 3 != 0) throw ReadError(path, p.number, "expected (X Y POINT3D_ID) triples");
    records.Put<uint64_t>(p.fields.size() / 3);
    for (size_t k = 0; k < p.fields.size(); k += 3) {
      records.Put<double>(ParseDouble(path, p.number, p.fields[k]));
      records.Put<double>(ParseDouble(path, p.number, p.fields[k + 1]));
      const std::string& id = p.fields[k + 2];
      records.Put<uint64_t>(id == "-1" ? kNoPoint : ParseUint(path, p.number, id, kNoPoint - 1));
    }
    ++n;
  }
  Out out;
  out.Put<uint64_t>(n);
  return out.data() + records.data();
}

std::string PointsToBinary(const std::string& path) {
  std::vector<TextLine> rows;
  for (TextLine& l : TextLines(path)) {
    if (!l.skip) rows.push_back(std::move(l));
  }
  Out out;
  out.Put<uint64_t>(rows.size());
  for (const TextLine& l : rows) {
    const auto& f = l.fields;
    if (f.size() < 8 || (f.size() - 8) % 2 != 0) {
      throw ReadError(path, l.number, "expected 'POINT3D_ID X Y Z R G B ERROR TRACK[]'");
    }
    out.Put<uint64_t>(ParseUint(path, l.number, f[0], kNoPoint - 1));
    for (int k = 1; k <= 3; ++k) out.Put<double>(ParseDouble(path, l.number, f[k]));
    for (int k = 4; k <= 6; ++k) out.Put<uint8_t>(static_cast<uint8_t>(ParseUint(path, l.number, f[k], 255)));
    out.Put<double>(ParseDouble(path, l.number, f[7]));
    out.Put<uint64_t>((f.size() - 8) / 2);
    for (size_t k = 8; k < f.size(); ++k) {
      out.Put<uint32_t>(static_cast<uint32_t>(ParseUint(path, l.number, f[k], UINT32_MAX)));
    }
  }
  return out.data();
}

// A temporary folder, removed with its files when it goes out of scope.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "uniat_colmap_XXXXXX").string();
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) == nullptr) throw std::runtime_error(pattern + ": cannot create");
    path_ = buffer.data();
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// "<tmp>/images.txt:LINE" in a message -> "<folder>/images.bin:OFFSET".
std::string MapText(const std::string& text, const std::string& tmp, const std::string& folder,
                    const std::vector<Transcoded>& maps) {
  std::string out = text;
  for (int f = 0; f < 3; ++f) {
    const std::string from = Join(tmp, std::string(kFiles[f]) + ".txt");
    const std::string to = Join(folder, std::string(kFiles[f]) + ".bin");
    const std::regex with_line(std::regex_replace(from, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                               ":([0-9]+)");
    std::string result;
    auto begin = std::sregex_iterator(out.begin(), out.end(), with_line);
    size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
      const size_t line = std::stoul((*it)[1].str());
      const uint64_t offset = line >= 1 && line <= maps[f].offsets.size() ? maps[f].offsets[line - 1] : 0;
      result += out.substr(last, it->position() - last) + to + ":" + std::to_string(offset);
      last = it->position() + it->length();
    }
    out = result + out.substr(last);
    size_t at;
    while ((at = out.find(from)) != std::string::npos) out.replace(at, from.size(), to);
  }
  return out;
}

}  // namespace

void ColmapBinaryToText(const std::string& binary_folder, const std::string& text_folder) {
  const std::vector<Transcoded> text = Transcode(binary_folder);
  fs::create_directories(text_folder);
  for (int f = 0; f < 3; ++f) {
    WriteFileAtomically(Join(text_folder, std::string(kFiles[f]) + ".txt"), text[f].text);
  }
}

void ColmapTextToBinary(const std::string& text_folder, const std::string& binary_folder) {
  std::string (*convert[3])(const std::string&) = {CamerasToBinary, ImagesToBinary, PointsToBinary};
  std::string data[3];
  for (int f = 0; f < 3; ++f) data[f] = convert[f](Join(text_folder, std::string(kFiles[f]) + ".txt"));
  fs::create_directories(binary_folder);
  for (int f = 0; f < 3; ++f) {
    WriteFileAtomically(Join(binary_folder, std::string(kFiles[f]) + ".bin"), data[f]);
  }
}

Project ReadColmapBinary(const std::string& folder, std::vector<std::string>* image_names) {
  const std::vector<Transcoded> text = Transcode(folder);
  TempFolder tmp;
  for (int f = 0; f < 3; ++f) {
    WriteFileAtomically(Join(tmp.path(), std::string(kFiles[f]) + ".txt"), text[f].text);
  }
  Project project;
  try {
    project = ReadColmap(tmp.path(), image_names);
  } catch (const ReadError& e) {
    // The text reader's finding, at the record it came from.
    for (int f = 0; f < 3; ++f) {
      if (e.path() != Join(tmp.path(), std::string(kFiles[f]) + ".txt")) continue;
      const uint64_t offset =
          e.line() >= 1 && static_cast<size_t>(e.line()) <= text[f].offsets.size()
              ? text[f].offsets[e.line() - 1] : 0;
      const std::string message = e.what();
      const size_t colon = message.find(": ", e.path().size());
      throw ReadError(Join(folder, std::string(kFiles[f]) + ".bin"),
                      offset <= static_cast<uint64_t>(INT_MAX) ? static_cast<int>(offset) : 0,
                      MapText(message.substr(colon + 2), tmp.path(), folder, text));
    }
    throw;
  }
  project.path = folder;
  for (int f = 0; f < 3; ++f) project.input_files[f] = Join(folder, std::string(kFiles[f]) + ".bin");
  project.block.observation_file = Join(folder, "images.bin");
  for (std::string& w : project.warnings) w = MapText(w, tmp.path(), folder, text);
  return project;
}

void WriteColmapBinary(const std::string& folder, const adjust::Block& block,
                       const std::vector<std::string>& image_names) {
  TempFolder tmp;
  WriteColmap(tmp.path(), block, image_names);
  ColmapTextToBinary(tmp.path(), folder);
}

}  // namespace uniat::io
