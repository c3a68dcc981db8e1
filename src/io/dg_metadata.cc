#include "io/dg_metadata.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>

#include "io/read_error.h"
#include "io/text_util.h"
#include "io/xml.h"

namespace uniat::io {
namespace {

// A finite number (TryNumber accepts inf and nan).
bool TryFinite(const std::string& t, double* v) { return TryNumber(t, v) && std::isfinite(*v); }

using Element = XmlElement;

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  const Element& Required(const Element& parent, const std::string& name) const {
    const Element* e = parent.Child(name);
    if (e == nullptr) {
      throw ReadError(path_, parent.line, "<" + parent.name + "> has no <" + name + ">");
    }
    return *e;
  }
  double Number(const Element& e) const {
    const std::string t = Trim(e.text);
    double v;
    if (!TryFinite(t, &v)) {
      throw ReadError(path_, e.line, "<" + e.name + ">: '" + t + "' is not a finite number");
    }
    return v;
  }
  double Number(const Element& parent, const std::string& name) const {
    return Number(Required(parent, name));
  }
  int Integer(const Element& parent, const std::string& name) const {
    const Element& e = Required(parent, name);
    const double v = Number(e);
    if (v != std::floor(v) || std::abs(v) > 1e9) {
      throw ReadError(path_, e.line, "<" + name + ">: expected an integer, got " + Trim(e.text));
    }
    return static_cast<int>(v);
  }
  std::string Text(const Element& parent, const std::string& name) const {
    return Trim(Required(parent, name).text);
  }
  // The numbers of a list row, exactly `count` of them.
  std::vector<double> Row(const Element& e, size_t count) const {
    const std::vector<std::string> tokens = Split(e.text);
    if (tokens.size() != count) {
      throw ReadError(path_, e.line, "<" + e.name + ">: expected " + std::to_string(count) +
                                         " numbers, got " + std::to_string(tokens.size()));
    }
    std::vector<double> v(count);
    for (size_t k = 0; k < count; ++k) {
      if (!TryFinite(tokens[k], &v[k])) {
        throw ReadError(path_, e.line, "<" + e.name + ">: value " + std::to_string(k + 1) +
                                           " '" + tokens[k] + "' is not a finite number");
      }
    }
    return v;
  }
  // Seconds of `e`'s UTC time since the origin.
  double Time(const Element& e, const std::string& origin) const {
    double s;
    if (!DgSecondsBetween(origin, Trim(e.text), &s)) {
      throw ReadError(path_, e.line, "<" + e.name + ">: '" + Trim(e.text) +
                                         "' is not a UTC time YYYY-MM-DDThh:mm:ss.sZ");
    }
    return s;
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Days since 1970-01-01 of a civil date (Howard Hinnant's algorithm).
long long DaysFromCivil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

bool ParseUtc(const std::string& t, long long* days, double* seconds) {
  int y, mo, d, h, mi;
  double s;
  char tail = 0;
  const int n = std::sscanf(t.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf%c", &y, &mo, &d, &h, &mi, &s, &tail);
  if (n < 6 || (n == 7 && tail != 'Z')) return false;
  if (mo < 1 || mo > 12 || d < 1 || d > 31 || h < 0 || h > 23 || mi < 0 || mi > 59 ||
      !(s >= 0.0 && s < 61.0)) {
    return false;
  }
  *days = DaysFromCivil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d));
  *seconds = h * 3600.0 + mi * 60.0 + s;
  return true;
}

}  // namespace

bool DgSecondsBetween(const std::string& reference, const std::string& time, double* seconds) {
  long long d0, d1;
  double s0, s1;
  if (!ParseUtc(reference, &d0, &s0) || !ParseUtc(time, &d1, &s1)) return false;
  *seconds = static_cast<double>(d1 - d0) * 86400.0 + (s1 - s0);
  return true;
}

namespace {

// The first child named BAND_* of `parent`, or nullptr.
const Element* FirstBand(const Element& parent) {
  for (const auto& c : parent.children) {
    if (c->name.rfind("BAND_", 0) == 0) return c.get();
  }
  return nullptr;
}

// <IMD>'s corners: the first BAND_* block, latitudes and longitudes checked.
void ReadCorners(const Reader& r, const Element& imd, DgMetadata* out) {
  const std::string& path = r.path();
  DgMetadata& dg = *out;
  const Element* band = FirstBand(imd);
  if (band == nullptr) throw ReadError(path, imd.line, "<IMD> has no BAND_* block (corners)");
  dg.corner_band = band->name;
  const char* corner_names[4] = {"UL", "UR", "LR", "LL"};
  for (int k = 0; k < 4; ++k) {
    const std::string c = corner_names[k];
    dg.corners[k].lat_deg = r.Number(*band, c + "LAT");
    dg.corners[k].lon_deg = r.Number(*band, c + "LON");
    if (!(std::abs(dg.corners[k].lat_deg) <= 90.0)) {
      throw ReadError(path, r.Required(*band, c + "LAT").line,
                      "<" + c + "LAT> must lie in [-90, 90] degrees, got " +
                          Trim(r.Required(*band, c + "LAT").text));
    }
    if (!(dg.corners[k].lon_deg >= -180.0 && dg.corners[k].lon_deg <= 360.0)) {
      throw ReadError(path, r.Required(*band, c + "LON").line,
                      "<" + c + "LON> must lie in [-180, 360] degrees, got " +
                          Trim(r.Required(*band, c + "LON").text));
    }
    if (const Element* hae = band->Child(c + "HAE")) {
      dg.corners[k].height_m = r.Number(*hae);
      dg.corners[k].has_height = true;
    }
  }
}

// <IMD><IMAGE>: satellite, first line time, line rate and the TLC knots
// (lines and times increasing; two knots from the average rate where fewer
// are given).
void ReadImageTiming(const Reader& r, const Element& imd, DgMetadata* out) {
  const std::string& path = r.path();
  DgMetadata& dg = *out;
  const Element& image = r.Required(imd, "IMAGE");
  dg.satellite_id = r.Text(image, "SATID");
  const Element& first_line = r.Required(image, "FIRSTLINETIME");
  dg.first_line_time_utc = Trim(first_line.text);
  r.Time(first_line, dg.first_line_time_utc);  // validates the format
  dg.line_rate_hz = r.Number(image, "AVGLINERATE");
  if (!(dg.line_rate_hz > 0.0)) {
    throw ReadError(path, r.Required(image, "AVGLINERATE").line, "<AVGLINERATE> must be > 0");
  }
  const Element* tlc_time = image.Child("TLCTIME");
  const Element* tlc_list = image.Child("TLCLISTList");
  if (tlc_time != nullptr && tlc_list != nullptr) {
    const double offset = r.Time(*tlc_time, dg.first_line_time_utc);
    for (const Element* row : tlc_list->All("TLCLIST")) {
      const std::vector<double> v = r.Row(*row, 2);
      const Eigen::Vector2d knot(v[0], offset + v[1]);
      if (!dg.tlc.empty() && !(knot[0] > dg.tlc.back()[0] && knot[1] > dg.tlc.back()[1])) {
        throw ReadError(path, row->line, "<TLCLIST>: lines and times must increase");
      }
      dg.tlc.push_back(knot);
    }
    if (image.Child("NUMTLC") != nullptr) {
      const Element* num = image.Child("NUMTLC");
      if (r.Integer(image, "NUMTLC") != static_cast<int>(dg.tlc.size())) {
        throw ReadError(path, num->line, "<NUMTLC> is " + Trim(num->text) + " but " +
                                             std::to_string(dg.tlc.size()) + " <TLCLIST> given");
      }
    }
  }
  if (dg.tlc.size() < 2) {
    // One knot (or none): the average line rate from it (or from line 0 at τ = 0).
    const Eigen::Vector2d k0 = dg.tlc.empty() ? Eigen::Vector2d(0.0, 0.0) : dg.tlc[0];
    dg.tlc = {k0, Eigen::Vector2d(k0[0] + dg.num_rows, k0[1] + dg.num_rows / dg.line_rate_hz)};
  }
}

// <EPH>: start, interval and the positions and velocities (each an orbit).
void ReadEphemeris(const Reader& r, const Element& eph, DgMetadata* out) {
  const std::string& path = r.path();
  DgMetadata& dg = *out;
  dg.eph_start_s = r.Time(r.Required(eph, "STARTTIME"), dg.first_line_time_utc);
  dg.eph_interval_s = r.Number(eph, "TIMEINTERVAL");
  if (!(dg.eph_interval_s > 0.0)) {
    throw ReadError(path, r.Required(eph, "TIMEINTERVAL").line, "<TIMEINTERVAL> must be > 0");
  }
  const Element& eph_list = r.Required(eph, "EPHEMLISTList");
  for (const Element* row : eph_list.All("EPHEMLIST")) {
    const std::vector<double> v = r.Row(*row, 13);
    if (v[0] != static_cast<double>(dg.positions_m.size() + 1)) {
      throw ReadError(path, row->line, "<EPHEMLIST>: index " + Split(row->text)[0] +
                                           ", expected " +
                                           std::to_string(dg.positions_m.size() + 1));
    }
    // An orbit: above the Earth's surface (its polar radius is 6357 km) and
    // nearer than 100 000 km (beyond the geostationary orbit), slower than
    // 20 km/s (escape speed in low orbit: 11 km/s).
    const Eigen::Vector3d position(v[1], v[2], v[3]), velocity(v[4], v[5], v[6]);
    if (!(position.norm() >= 6.3e6 && position.norm() <= 1e8)) {
      throw ReadError(path, row->line, "<EPHEMLIST>: the position (ECEF m) is " +
                                           std::to_string(position.norm() / 1e3) +
                                           " km from the Earth's centre, not an orbit (6300 to "
                                           "100 000 km)");
    }
    if (!(velocity.norm() <= 2e4)) {
      throw ReadError(path, row->line, "<EPHEMLIST>: the velocity is " +
                                           std::to_string(velocity.norm()) +
                                           " m/s, faster than any orbit (20 000 m/s)");
    }
    dg.positions_m.push_back(position);
    dg.velocities_m_s.push_back(velocity);
  }
  const int num_eph = r.Integer(eph, "NUMPOINTS");
  if (num_eph != static_cast<int>(dg.positions_m.size())) {
    throw ReadError(path, r.Required(eph, "NUMPOINTS").line,
                    "<NUMPOINTS> is " + std::to_string(num_eph) + " but " +
                        std::to_string(dg.positions_m.size()) + " <EPHEMLIST> given");
  }
  if (dg.positions_m.size() < 2) throw ReadError(path, eph_list.line, "fewer than 2 <EPHEMLIST>");
}

// <ATT>: start, interval and the unit quaternions.
void ReadAttitude(const Reader& r, const Element& att, DgMetadata* out) {
  const std::string& path = r.path();
  DgMetadata& dg = *out;
  dg.att_start_s = r.Time(r.Required(att, "STARTTIME"), dg.first_line_time_utc);
  dg.att_interval_s = r.Number(att, "TIMEINTERVAL");
  if (!(dg.att_interval_s > 0.0)) {
    throw ReadError(path, r.Required(att, "TIMEINTERVAL").line, "<TIMEINTERVAL> must be > 0");
  }
  const Element& att_list = r.Required(att, "ATTLISTList");
  for (const Element* row : att_list.All("ATTLIST")) {
    const std::vector<double> v = r.Row(*row, 15);
    if (v[0] != static_cast<double>(dg.quaternions.size() + 1)) {
      throw ReadError(path, row->line, "<ATTLIST>: index " + Split(row->text)[0] +
                                           ", expected " +
                                           std::to_string(dg.quaternions.size() + 1));
    }
    const Eigen::Vector4d q(v[1], v[2], v[3], v[4]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      throw ReadError(path, row->line, "<ATTLIST>: quaternion norm " + std::to_string(q.norm()) +
                                           " is not 1");
    }
    dg.quaternions.push_back(q);
  }
  const int num_att = r.Integer(att, "NUMPOINTS");
  if (num_att != static_cast<int>(dg.quaternions.size())) {
    throw ReadError(path, r.Required(att, "NUMPOINTS").line,
                    "<NUMPOINTS> is " + std::to_string(num_att) + " but " +
                        std::to_string(dg.quaternions.size()) + " <ATTLIST> given");
  }
  if (dg.quaternions.size() < 4) throw ReadError(path, att_list.line, "fewer than 4 <ATTLIST>");
}

// <GEO>: principal distance, camera position and attitude in the body, and
// the one detector array.
void ReadCameraGeometry(const Reader& r, const Element& geo_element, DgMetadata* out) {
  const std::string& path = r.path();
  DgMetadata& dg = *out;
  const Element* geo = &geo_element;
  dg.principal_distance_mm = r.Number(r.Required(*geo, "PRINCIPAL_DISTANCE"), "PD");
  if (!(dg.principal_distance_mm > 0.0)) {
    throw ReadError(path, r.Required(*geo, "PRINCIPAL_DISTANCE").line, "<PD> must be > 0");
  }
  if (const Element* pc = geo->Child("PERSPECTIVE_CENTER")) {
    dg.perspective_centre_m = Eigen::Vector3d(r.Number(*pc, "CX"), r.Number(*pc, "CY"),
                                              r.Number(*pc, "CZ"));
  }
  if (const Element* ca = geo->Child("CAMERA_ATTITUDE")) {
    dg.camera_attitude = Eigen::Vector4d(r.Number(*ca, "QCS1"), r.Number(*ca, "QCS2"),
                                         r.Number(*ca, "QCS3"), r.Number(*ca, "QCS4"));
    if (std::abs(dg.camera_attitude.norm() - 1.0) > 1e-3) {
      throw ReadError(path, ca->line, "<CAMERA_ATTITUDE>: quaternion is not of unit norm");
    }
  }
  if (const Element* od = geo->Child("OPTICAL_DISTORTION")) {
    dg.optical_polyorder = r.Integer(*od, "POLYORDER");
  }
  const Element& mounting = r.Required(*geo, "DETECTOR_MOUNTING");
  const Element* mband = FirstBand(mounting);
  if (mband == nullptr) throw ReadError(path, mounting.line, "<DETECTOR_MOUNTING> has no BAND_*");
  const std::vector<const Element*> arrays = mband->All("DETECTOR_ARRAY");
  if (arrays.empty()) throw ReadError(path, mband->line, "<" + mband->name + "> has no <DETECTOR_ARRAY>");
  if (arrays.size() > 1) {
    throw ReadError(path, arrays[1]->line,
                    "more than one <DETECTOR_ARRAY> (staggered arrays) is not supported");
  }
  const Element& det = *arrays[0];
  dg.detector_origin_x_mm = r.Number(det, "DETORIGINX");
  dg.detector_origin_y_mm = r.Number(det, "DETORIGINY");
  dg.detector_rotation_deg = r.Number(det, "DETROTANGLE");
  dg.detector_pitch_mm = r.Number(det, "DETPITCH");
  if (!(dg.detector_pitch_mm > 0.0)) {
    throw ReadError(path, r.Required(det, "DETPITCH").line, "<DETPITCH> must be > 0");
  }
}

// <TIL> (optional): the image's tiles.
void ReadTiles(const Reader& r, const Element& root, DgMetadata* out) {
  if (const Element* til = root.Child("TIL")) {
    for (const Element* tile : til->All("TILE")) {
      DgTile t;
      t.filename = r.Text(*tile, "FILENAME");
      t.ul_row = r.Integer(*tile, "ULROWOFFSET");
      t.ul_col = r.Integer(*tile, "ULCOLOFFSET");
      t.lr_row = r.Integer(*tile, "LRROWOFFSET");
      t.lr_col = r.Integer(*tile, "LRCOLOFFSET");
      out->tiles.push_back(t);
    }
  }
}

}  // namespace

DgMetadata ParseDgMetadata(const std::string& text, const std::string& path) {
  const std::unique_ptr<Element> root = ParseXml(text, path);
  Reader r(path);
  if (root->name != "isd") {
    throw ReadError(path, root->line, "not DigitalGlobe/Maxar metadata: root element <" +
                                          root->name + ">, expected <isd>");
  }
  DgMetadata dg;
  dg.source = path;
  const Element& imd = r.Required(*root, "IMD");
  dg.num_rows = r.Integer(imd, "NUMROWS");
  dg.num_columns = r.Integer(imd, "NUMCOLUMNS");
  if (dg.num_rows <= 0 || dg.num_columns <= 0) {
    throw ReadError(path, r.Required(imd, "NUMROWS").line, "image size must be > 0");
  }
  if (const Element* desc = imd.Child("IMAGEDESCRIPTOR")) dg.image_descriptor = Trim(desc->text);
  ReadCorners(r, imd, &dg);
  ReadImageTiming(r, imd, &dg);
  // The rigorous model's blocks; a map-projected product has none of them.
  auto required_block = [&](const char* block, const char* what) -> const Element& {
    if (const Element* e = root->Child(block)) return *e;
    std::string why = std::string("<isd> has no <") + block + "> block (" + what + ")";
    if (!dg.image_descriptor.empty()) {
      why += "; IMAGEDESCRIPTOR " + dg.image_descriptor +
             " (a map-projected product carries no rigorous sensor model)";
    }
    throw ReadError(path, root->line, why);
  };
  ReadEphemeris(r, required_block("EPH", "ephemeris"), &dg);
  ReadAttitude(r, required_block("ATT", "attitude"), &dg);
  ReadCameraGeometry(r, required_block("GEO", "camera geometry"), &dg);
  ReadTiles(r, *root, &dg);
  return dg;
}

DgMetadata ReadDgMetadata(const std::string& path) {
  RefuseFolder(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReadError(path, 0, "cannot open the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return ParseDgMetadata(buffer.str(), path);
}

models::SampledEphemeris SampledEphemerisFromDg(const DgMetadata& dg) {
  if (dg.optical_polyorder > 0) {
    throw ReadError(dg.source, 0, "GEO optical distortion POLYORDER " +
                                      std::to_string(dg.optical_polyorder) +
                                      " is not supported (only 0)");
  }
  models::SampledEphemeris e;
  e.position_start_s = dg.eph_start_s;
  e.position_interval_s = dg.eph_interval_s;
  e.positions_m = dg.positions_m;
  e.velocities_m_s = dg.velocities_m_s;
  e.attitude_start_s = dg.att_start_s;
  e.attitude_interval_s = dg.att_interval_s;
  for (const Eigen::Vector4d& q : dg.quaternions) {
    e.body_to_ecef.emplace_back(q[3], q[0], q[1], q[2]);  // scalar last -> Eigen (w, x, y, z)
  }
  e.line_times = dg.tlc;
  e.num_rows = dg.num_rows;
  e.num_columns = dg.num_columns;
  e.principal_distance_mm = dg.principal_distance_mm;
  e.detector_origin_x_mm = dg.detector_origin_x_mm;
  e.detector_origin_y_mm = dg.detector_origin_y_mm;
  e.detector_rotation_rad = dg.detector_rotation_deg * M_PI / 180.0;
  e.detector_pitch_mm = dg.detector_pitch_mm;
  e.perspective_centre_body_m = dg.perspective_centre_m;
  const Eigen::Vector4d& c = dg.camera_attitude;
  e.camera_to_body = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  e.velocity_aberration = true;
  return e;
}

}  // namespace uniat::io
