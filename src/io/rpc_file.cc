#include "io/rpc_file.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include "io/read_error.h"
#include "io/text_util.h"
#include "io/xml.h"

namespace uniat::io {
namespace {

constexpr int kTerms = 20;
constexpr int kScalars = 10;
constexpr int kBlocks = 4;

// Canonical (RPC00B / _RPC.TXT) names, in RpcFile / model order.
const char* const kScalarNames[kScalars] = {"LINE_OFF",   "SAMP_OFF",   "LAT_OFF",  "LONG_OFF",
                                            "HEIGHT_OFF", "LINE_SCALE", "SAMP_SCALE", "LAT_SCALE",
                                            "LONG_SCALE", "HEIGHT_SCALE"};
const char* const kBlockNames[kBlocks] = {"LINE_NUM_COEFF", "LINE_DEN_COEFF", "SAMP_NUM_COEFF",
                                          "SAMP_DEN_COEFF"};
// The same in the RPB layout (compared case-insensitively) and in DigitalGlobe XML.
const char* const kRpbScalarNames[kScalars] = {
    "lineOffset", "sampOffset", "latOffset", "longOffset", "heightOffset",
    "lineScale",  "sampScale",  "latScale",  "longScale",  "heightScale"};
const char* const kRpbBlockNames[kBlocks] = {"lineNumCoef", "lineDenCoef", "sampNumCoef",
                                             "sampDenCoef"};
const char* const kDgScalarNames[kScalars] = {
    "LINEOFFSET", "SAMPOFFSET", "LATOFFSET", "LONGOFFSET", "HEIGHTOFFSET",
    "LINESCALE",  "SAMPSCALE",  "LATSCALE",  "LONGSCALE",  "HEIGHTSCALE"};
const char* const kDgBlockNames[kBlocks] = {"LINENUMCOEF", "LINEDENCOEF", "SAMPNUMCOEF",
                                            "SAMPDENCOEF"};

double Number(const std::string& t, const std::string& path, int line, const std::string& what) {
  double v;
  if (!TryNumber(t, &v)) throw ReadError(path, line, what + ": '" + t + "' is not a number");
  if (!std::isfinite(v)) throw ReadError(path, line, what + ": '" + t + "' is not finite");
  return v;
}

std::string Shown(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

bool CheckRpcScalar(int k, double v, std::string* why) {
  const char* const units[kScalars] = {"px", "px", "degrees", "degrees", "m",
                                       "px", "px", "degrees", "degrees", "m"};
  auto fail = [&](const std::string& rule) {
    *why = "must " + rule + " (" + units[k] + "), got " + Shown(v);
    return false;
  };
  if (!std::isfinite(v)) return fail("be finite");
  switch (k) {
    case 2:
      return std::abs(v) <= 90.0 || fail("lie in [-90, 90]");
    case 3:
      return (v >= -180.0 && v <= 360.0) || fail("lie in [-180, 360]");
    case 4:
      return std::abs(v) <= 1e5 || fail("lie within 100 km of the ellipsoid");
    case 5:
    case 6:
      return v > 0.0 || fail("be > 0");
    case 7:
      return (v != 0.0 && std::abs(v) <= 90.0) || fail("be non-zero with |LAT_SCALE| <= 90");
    case 8:
      return (v != 0.0 && std::abs(v) <= 180.0) || fail("be non-zero with |LONG_SCALE| <= 180");
    case 9:
      return (v > 0.0 && v <= 1e5) || fail("lie in (0, 100 km]");
    default:
      return true;
  }
}

namespace {

// Collects the 90 numbers with the line each came from, and checks that every
// one is there exactly once.
class Collector {
 public:
  Collector(std::string path, const char* const* scalar_names, const char* const* block_names,
            bool indexed_terms)
      : path_(std::move(path)),
        scalar_names_(scalar_names),
        block_names_(block_names),
        indexed_terms_(indexed_terms) {
    std::fill(std::begin(scalar_line_), std::end(scalar_line_), 0);
    for (auto& b : term_line_) std::fill(std::begin(b), std::end(b), 0);
  }

  void SetScalar(int k, double v, int line) {
    if (scalar_line_[k] != 0) {
      throw ReadError(path_, line, std::string("duplicate ") + scalar_names_[k] +
                                       " (first given at line " +
                                       std::to_string(scalar_line_[k]) + ")");
    }
    scalar_[k] = v;
    scalar_line_[k] = line;
  }

  // Term i (0-based) of block b.
  void SetTerm(int b, int i, double v, int line) {
    if (term_line_[b][i] != 0) {
      throw ReadError(path_, line, "duplicate " + TermName(b, i) + " (first given at line " +
                                       std::to_string(term_line_[b][i]) + ")");
    }
    term_[b][i] = v;
    term_line_[b][i] = line;
  }

  // A whole block of values from one place (line: where it starts).
  void SetBlock(int b, const std::vector<std::string>& tokens, int line) {
    if (static_cast<int>(tokens.size()) != kTerms) {
      throw ReadError(path_, line, std::string(block_names_[b]) + ": expected " +
                                       std::to_string(kTerms) + " coefficients (RPC00B), got " +
                                       std::to_string(tokens.size()));
    }
    for (int i = 0; i < kTerms; ++i) {
      SetTerm(b, i, Number(tokens[i], path_, line, TermName(b, i)), line);
    }
  }

  bool any() const {
    for (int k = 0; k < kScalars; ++k) {
      if (scalar_line_[k] != 0) return true;
    }
    for (int b = 0; b < kBlocks; ++b) {
      for (int i = 0; i < kTerms; ++i) {
        if (term_line_[b][i] != 0) return true;
      }
    }
    return false;
  }

  // `where`: the line to blame for a key missing altogether (0: the file).
  void Finish(RpcFile* rpc, int where = 0) const {
    for (int k = 0; k < kScalars; ++k) {
      if (scalar_line_[k] == 0) {
        throw ReadError(path_, where, std::string("missing ") + scalar_names_[k]);
      }
    }
    for (int b = 0; b < kBlocks; ++b) {
      int count = 0, last = 0, first_missing = -1;
      for (int i = 0; i < kTerms; ++i) {
        if (term_line_[b][i] != 0) {
          ++count;
          last = std::max(last, term_line_[b][i]);
        } else if (first_missing < 0) {
          first_missing = i;
        }
      }
      if (count == 0) {
        throw ReadError(path_, where, std::string("missing ") + block_names_[b] + " (" +
                                          std::to_string(kTerms) + " coefficients)");
      }
      if (count < kTerms) {
        throw ReadError(path_, last, std::string(block_names_[b]) + ": " + std::to_string(count) +
                                         " of " + std::to_string(kTerms) +
                                         " coefficients given, " + TermName(b, first_missing) +
                                         " missing");
      }
    }
    // Scales 5..9 divide.
    for (int k = 5; k < kScalars; ++k) {
      if (scalar_[k] == 0.0) {
        throw ReadError(path_, scalar_line_[k],
                        std::string(scalar_names_[k]) + " must not be zero");
      }
    }
    for (int k = 0; k < kScalars; ++k) {
      std::string why;
      if (!CheckRpcScalar(k, scalar_[k], &why)) {
        throw ReadError(path_, scalar_line_[k], std::string(scalar_names_[k]) + " " + why);
      }
    }
    double* out[kScalars] = {&rpc->line_off,   &rpc->samp_off,   &rpc->lat_off,
                             &rpc->long_off,   &rpc->height_off, &rpc->line_scale,
                             &rpc->samp_scale, &rpc->lat_scale,  &rpc->long_scale,
                             &rpc->height_scale};
    for (int k = 0; k < kScalars; ++k) *out[k] = scalar_[k];
    std::array<double, kTerms>* blocks[kBlocks] = {&rpc->line_num, &rpc->line_den, &rpc->samp_num,
                                                   &rpc->samp_den};
    for (int b = 0; b < kBlocks; ++b) {
      for (int i = 0; i < kTerms; ++i) (*blocks[b])[i] = term_[b][i];
    }
    for (int b : {1, 3}) {
      if (term_[b][0] == 0.0) {
        throw ReadError(path_, term_line_[b][0],
                        TermName(b, 0) + " (the constant denominator term) must not be zero");
      }
    }
  }

  std::string TermName(int b, int i) const {
    return indexed_terms_ ? std::string(block_names_[b]) + "_" + std::to_string(i + 1)
                          : std::string(block_names_[b]) + " coefficient " + std::to_string(i + 1);
  }

 private:
  std::string path_;
  const char* const* scalar_names_;
  const char* const* block_names_;
  bool indexed_terms_;
  double scalar_[kScalars] = {};
  int scalar_line_[kScalars];
  double term_[kBlocks][kTerms] = {};
  int term_line_[kBlocks][kTerms];
};

int FindName(const char* const* names, int n, const std::string& key, bool ignore_case) {
  for (int i = 0; i < n; ++i) {
    if (ignore_case ? Upper(names[i]) == Upper(key) : key == names[i]) return i;
  }
  return -1;
}

// Block b and 0-based term of "LINE_NUM_COEFF_7", or b = -1. Throws for an
// index outside 1..20.
int ParseIndexedTerm(const std::string& key, const char* const* block_names, int* term,
                     const std::string& path, int line) {
  for (int b = 0; b < kBlocks; ++b) {
    const std::string prefix = std::string(block_names[b]) + "_";
    if (key.size() > prefix.size() && key.compare(0, prefix.size(), prefix) == 0) {
      const std::string digits = key.substr(prefix.size());
      if (!std::all_of(digits.begin(), digits.end(),
                       [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
        return -1;
      }
      const int n = std::atoi(digits.c_str());
      if (digits.size() > 3 || n < 1 || n > kTerms) {
        throw ReadError(path, line, key + ": term index " + digits + " outside 1.." +
                                        std::to_string(kTerms) + " (RPC00B has " +
                                        std::to_string(kTerms) + " terms)");
      }
      *term = n - 1;
      return b;
    }
  }
  return -1;
}

// ---------------------------------------------------------------------------
// _RPC.TXT: "KEY: value [unit]" or "KEY=value", one a line.
RpcFile ParseKeyValue(const std::string& text, const std::string& path) {
  RpcFile rpc;
  rpc.format = RpcFormat::kKeyValueText;
  Collector c(path, kScalarNames, kBlockNames, true);
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string s = Trim(raw);
    if (s.empty() || s[0] == '#') continue;
    const size_t sep = s.find_first_of(":=");
    if (sep == std::string::npos) {
      throw ReadError(path, line, "expected 'KEY: value', got '" + s + "'");
    }
    const std::string key = Upper(Trim(s.substr(0, sep)));
    const std::vector<std::string> tokens = Split(s.substr(sep + 1));
    const int k = FindName(kScalarNames, kScalars, key, false);
    if (k >= 0) {
      if (tokens.empty()) throw ReadError(path, line, key + ": no value");
      // "+005124.00 pixels": one number, then at most a unit word.
      for (size_t t = 1; t < tokens.size(); ++t) {
        double ignored;
        if (TryNumber(tokens[t], &ignored)) {
          throw ReadError(path, line, key + ": expected one value, got " +
                                          std::to_string(tokens.size()));
        }
      }
      c.SetScalar(k, Number(tokens[0], path, line, key), line);
      continue;
    }
    const int whole = FindName(kBlockNames, kBlocks, key, false);
    if (whole >= 0) {
      c.SetBlock(whole, tokens, line);
      continue;
    }
    int term = 0;
    const int b = ParseIndexedTerm(key, kBlockNames, &term, path, line);
    if (b >= 0) {
      if (tokens.size() != 1) {
        throw ReadError(path, line, key + ": expected one value, got " +
                                        std::to_string(tokens.size()));
      }
      c.SetTerm(b, term, Number(tokens[0], path, line, key), line);
      continue;
    }
    double v;
    if (key == "ERR_BIAS" && !tokens.empty() && TryNumber(tokens[0], &v)) rpc.err_bias = v;
    if (key == "ERR_RAND" && !tokens.empty() && TryNumber(tokens[0], &v)) rpc.err_rand = v;
    // Other keys (units, error estimates, vendor extras) are not RPC00B terms.
  }
  if (!c.any()) {
    throw ReadError(path, 0,
                    "unsupported RPC file: no RPC00B keys (LINE_OFF, LINE_NUM_COEFF_1, ...); "
                    "supported are _RPC.TXT key: value text, .RPB, DigitalGlobe/Maxar XML and "
                    "DIMAP RPC XML");
  }
  c.Finish(&rpc);
  return rpc;
}

// ---------------------------------------------------------------------------
// .RPB: statements "name = value;" with lists "name = (v1, v2, ...);".
RpcFile ParseRpb(const std::string& text, const std::string& path) {
  RpcFile rpc;
  rpc.format = RpcFormat::kRpb;
  Collector c(path, kRpbScalarNames, kRpbBlockNames, false);
  int line = 1;
  size_t pos = 0;
  while (pos < text.size()) {
    // One statement up to ';', remembering the line of each character.
    std::string stmt;
    std::vector<int> lines;
    bool in_quotes = false, group_line = false;
    while (pos < text.size() && (in_quotes || text[pos] != ';')) {
      const char ch = text[pos++];
      if (ch == '"') in_quotes = !in_quotes;
      stmt.push_back(ch);
      lines.push_back(line);
      if (ch == '\n') {
        ++line;
        // "BEGIN_GROUP = IMAGE" and "END_GROUP = IMAGE" end at the line's end,
        // without a ';'.
        const std::string head = Upper(Trim(stmt));
        if (head.rfind("BEGIN_GROUP", 0) == 0 || head.rfind("END_GROUP", 0) == 0) {
          group_line = true;
          break;
        }
      }
    }
    const bool terminated = group_line || pos < text.size();
    if (!group_line && terminated) ++pos;  // the ';'
    // Line of the statement's first visible character.
    size_t first = 0;
    while (first < stmt.size() && std::isspace(static_cast<unsigned char>(stmt[first]))) ++first;
    if (first == stmt.size()) continue;
    const int stmt_line = lines[first];
    const size_t eq = stmt.find('=');
    const std::string key = Trim(stmt.substr(0, eq == std::string::npos ? stmt.size() : eq));
    if (eq == std::string::npos) {
      if (Upper(key) == "END") continue;
      throw ReadError(path, stmt_line, "expected 'name = value;', got '" + Trim(stmt) + "'");
    }
    if (!terminated) throw ReadError(path, stmt_line, key + ": missing ';' at the end of the file");
    const std::string value = Trim(stmt.substr(eq + 1));
    const std::string ukey = Upper(key);
    if (ukey == "BEGIN_GROUP" || ukey == "END_GROUP") continue;
    if (ukey == "SPECID") {
      std::string spec = value;
      spec.erase(std::remove(spec.begin(), spec.end(), '"'), spec.end());
      if (Upper(Trim(spec)) != "RPC00B") {
        throw ReadError(path, stmt_line, "SpecId " + spec + " is not supported (RPC00B only)");
      }
      continue;
    }
    const int k = FindName(kRpbScalarNames, kScalars, key, true);
    if (k >= 0) {
      c.SetScalar(k, Number(value, path, stmt_line, kRpbScalarNames[k]), stmt_line);
      continue;
    }
    const int b = FindName(kRpbBlockNames, kBlocks, key, true);
    if (b >= 0) {
      const size_t open = stmt.find('(', eq), close = stmt.rfind(')');
      if (open == std::string::npos || close == std::string::npos || close < open) {
        throw ReadError(path, stmt_line, std::string(kRpbBlockNames[b]) +
                                             ": expected a list '(c1, c2, ..., c20)'");
      }
      // Comma-separated numbers, each blamed on its own line.
      std::vector<std::pair<std::string, int>> items;
      size_t start = open + 1;
      for (size_t i = open + 1; i <= close; ++i) {
        if (i == close || stmt[i] == ',') {
          size_t s = start;
          while (s < i && std::isspace(static_cast<unsigned char>(stmt[s]))) ++s;
          items.push_back({Trim(stmt.substr(start, i - start)), s < i ? lines[s] : lines[i]});
          start = i + 1;
        }
      }
      if (items.size() == 1 && items[0].first.empty()) items.clear();
      if (static_cast<int>(items.size()) != kTerms) {
        throw ReadError(path, stmt_line, std::string(kRpbBlockNames[b]) + ": expected " +
                                             std::to_string(kTerms) +
                                             " coefficients (RPC00B), got " +
                                             std::to_string(items.size()));
      }
      for (int i = 0; i < kTerms; ++i) {
        c.SetTerm(b, i, Number(items[i].first, path, items[i].second, c.TermName(b, i)),
                  items[i].second);
      }
      continue;
    }
    double v;
    if (ukey == "ERRBIAS" && TryNumber(value, &v)) rpc.err_bias = v;
    if (ukey == "ERRRAND" && TryNumber(value, &v)) rpc.err_rand = v;
  }
  c.Finish(&rpc);
  return rpc;
}

// The single number an element holds.
double ElementNumber(const XmlElement& e, const std::string& path) {
  const std::vector<std::string> tokens = Split(e.text);
  if (tokens.size() != 1) {
    throw ReadError(path, e.line, "<" + e.name + ">: expected one number, got " +
                                      std::to_string(tokens.size()) + " value(s)");
  }
  return Number(tokens[0], path, e.line, "<" + e.name + ">");
}

int ElementCount(const XmlElement& e, const std::string& path) {
  const double v = ElementNumber(e, path);
  if (!(v >= 0.0 && v <= 1e9 && v == std::floor(v))) {
    throw ReadError(path, e.line, "<" + e.name + ">: expected a pixel count (an integer in [0, 1e9]), got " +
                                      Trim(e.text));
  }
  return static_cast<int>(v);
}

const XmlElement& Required(const XmlElement& parent, const std::string& name,
                           const std::string& path) {
  const XmlElement* e = parent.Child(name);
  if (e == nullptr) {
    throw ReadError(path, parent.line, "<" + parent.name + "> has no <" + name + ">");
  }
  return *e;
}

// DigitalGlobe/Maxar XML: <isd><RPB><IMAGE>.
RpcFile ParseDigitalGlobe(const XmlElement& root, const std::string& path) {
  RpcFile rpc;
  rpc.format = RpcFormat::kDigitalGlobeXml;
  const XmlElement* rpb = root.Child("RPB");
  if (rpb == nullptr) {
    throw ReadError(path, root.line, "DigitalGlobe/Maxar XML <isd> without an <RPB> block");
  }
  if (const XmlElement* spec = rpb->Child("SPECID")) {
    const std::string id = Trim(spec->text);
    if (id != "RPC00B") {
      throw ReadError(path, spec->line, "<SPECID> " + id + " is not supported (RPC00B only)");
    }
  }
  const XmlElement& image = Required(*rpb, "IMAGE", path);
  Collector c(path, kDgScalarNames, kDgBlockNames, false);
  for (int k = 0; k < kScalars; ++k) {
    const XmlElement& e = Required(image, kDgScalarNames[k], path);
    c.SetScalar(k, ElementNumber(e, path), e.line);
  }
  for (int b = 0; b < kBlocks; ++b) {
    const XmlElement* e = image.Descendant(kDgBlockNames[b]);
    if (e == nullptr) {
      throw ReadError(path, image.line, "<" + image.name + "> of <RPB> has no <" +
                                            kDgBlockNames[b] + ">");
    }
    c.SetBlock(b, Split(e->text), e->line);
  }
  c.Finish(&rpc, image.line);
  double v;
  const XmlElement* bias = image.Child("ERRBIAS");
  const XmlElement* rand = image.Child("ERRRAND");
  if (bias != nullptr && TryNumber(Trim(bias->text), &v)) rpc.err_bias = v;
  if (rand != nullptr && TryNumber(Trim(rand->text), &v)) rpc.err_rand = v;
  if (const XmlElement* imd = root.Child("IMD")) {
    const XmlElement* rows = imd->Child("NUMROWS");
    const XmlElement* cols = imd->Child("NUMCOLUMNS");
    if (rows != nullptr && cols != nullptr) {
      rpc.image_rows = ElementCount(*rows, path);
      rpc.image_cols = ElementCount(*cols, path);
    }
  }
  return rpc;
}

// Pléiades / SPOT 6-7 DIMAP: <Dimap_Document><Rational_Function_Model>.
RpcFile ParseDimap(const XmlElement& root, const std::string& path) {
  RpcFile rpc;
  rpc.format = RpcFormat::kDimapXml;
  const XmlElement* rfm = root.Descendant("Rational_Function_Model");
  if (rfm == nullptr) {
    throw ReadError(path, root.line,
                    "DIMAP document without a <Rational_Function_Model> (not an RPC DIMAP file)");
  }
  const XmlElement* global = rfm->Child("Global_RFM");
  if (global == nullptr) global = rfm;
  // Ground -> image: DIMAP v2 <Inverse_Model>, v3 <GroundtoImage_Values>.
  const XmlElement* inverse = global->Descendant("Inverse_Model");
  if (inverse == nullptr) inverse = global->Descendant("GroundtoImage_Values");
  if (inverse == nullptr) {
    throw ReadError(path, global->line, "<" + global->name +
                                            "> has no <Inverse_Model> (the ground -> image RPC)");
  }
  Collector c(path, kScalarNames, kBlockNames, true);
  for (const auto& e : inverse->children) {
    int term = 0;
    const int b = ParseIndexedTerm(e->name, kBlockNames, &term, path, e->line);
    if (b >= 0) c.SetTerm(b, term, ElementNumber(*e, path), e->line);
  }
  for (int k = 0; k < kScalars; ++k) {
    const XmlElement* e = global->Descendant(kScalarNames[k]);
    if (e == nullptr) {
      throw ReadError(path, global->line,
                      "<" + global->name + "> has no <" + kScalarNames[k] + ">");
    }
    c.SetScalar(k, ElementNumber(*e, path), e->line);
  }
  c.Finish(&rpc, inverse->line);
  // DIMAP counts pixels from 1 (v2); v3 states the origin in its
  // <ImagetoGround_Validity_Domain>.
  const XmlElement* v3 = global->Descendant("ImagetoGround_Validity_Domain");
  const XmlElement* domain =
      v3 != nullptr ? v3 : global->Descendant("Direct_Model_Validity_Domain");
  double first_row = 1.0, first_col = 1.0;
  if (v3 != nullptr) {
    if (const XmlElement* e = v3->Child("FIRST_ROW")) first_row = ElementNumber(*e, path);
    if (const XmlElement* e = v3->Child("FIRST_COL")) first_col = ElementNumber(*e, path);
  }
  rpc.pixel_origin_line = first_row;
  rpc.pixel_origin_sample = first_col;
  rpc.line_off -= first_row;
  rpc.samp_off -= first_col;
  if (domain != nullptr) {
    const XmlElement* fr = domain->Child("FIRST_ROW");
    const XmlElement* fc = domain->Child("FIRST_COL");
    const XmlElement* lr = domain->Child("LAST_ROW");
    const XmlElement* lc = domain->Child("LAST_COL");
    if (fr && fc && lr && lc) {
      const int first_r = ElementCount(*fr, path), first_c = ElementCount(*fc, path);
      const int last_r = ElementCount(*lr, path), last_c = ElementCount(*lc, path);
      if (last_r < first_r || last_c < first_c) {
        throw ReadError(path, domain->line, "<" + domain->name + ">: LAST_ROW/LAST_COL before FIRST_ROW/FIRST_COL");
      }
      rpc.image_rows = last_r - first_r + 1;
      rpc.image_cols = last_c - first_c + 1;
    }
  }
  return rpc;
}

RpcFile ParseXmlRpc(const std::string& text, const std::string& path) {
  const std::unique_ptr<XmlElement> root = ParseXml(text, path);
  if (root->name == "isd") return ParseDigitalGlobe(*root, path);
  if (root->name == "Dimap_Document") return ParseDimap(*root, path);
  throw ReadError(path, root->line,
                  "unsupported RPC file: XML root element <" + root->name +
                      ">; supported are DigitalGlobe/Maxar <isd> with an <RPB> block and "
                      "DIMAP <Dimap_Document> with a <Rational_Function_Model>");
}

bool LooksLikeRpb(const std::string& text) {
  const std::string u = Upper(text.substr(0, std::min<size_t>(text.size(), 4096)));
  return u.find("BEGIN_GROUP") != std::string::npos ||
         (u.find("LINEOFFSET") != std::string::npos && u.find(';') != std::string::npos);
}

}  // namespace

const char* RpcFormatName(RpcFormat format) {
  switch (format) {
    case RpcFormat::kKeyValueText:
      return "RPC text (KEY: value)";
    case RpcFormat::kRpb:
      return "RPB";
    case RpcFormat::kDigitalGlobeXml:
      return "DigitalGlobe/Maxar XML";
    case RpcFormat::kDimapXml:
      return "DIMAP RPC XML";
  }
  return "?";
}

RpcFile ParseRpcText(const std::string& text, const std::string& path) {
  size_t first = 0;
  // A UTF-8 byte-order mark, then blanks.
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) first = 3;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  if (first == text.size()) throw ReadError(path, 0, "empty file");
  RpcFile rpc;
  if (text[first] == '<') {
    rpc = ParseXmlRpc(text, path);
  } else if (LooksLikeRpb(text)) {
    rpc = ParseRpb(text, path);
  } else {
    rpc = ParseKeyValue(text, path);
  }
  rpc.source = path;
  return rpc;
}

RpcFile ReadRpcFile(const std::string& path) {
  RefuseFolder(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseRpcText(buffer.str(), path);
}

std::vector<double> RpcModelParams(const RpcFile& rpc, const std::array<double, 6>& bias) {
  std::vector<double> p(bias.begin(), bias.end());
  for (double v : {rpc.line_off, rpc.samp_off, rpc.lat_off, rpc.long_off, rpc.height_off,
                   rpc.line_scale, rpc.samp_scale, rpc.lat_scale, rpc.long_scale,
                   rpc.height_scale}) {
    p.push_back(v);
  }
  for (const auto* block : {&rpc.line_num, &rpc.line_den, &rpc.samp_num, &rpc.samp_den}) {
    p.insert(p.end(), block->begin(), block->end());
  }
  return p;
}

}  // namespace uniat::io
