// Ouster metadata parsing (flat legacy and nested current layouts), serialisation and the
// OS-1-128 model a simulator uses. Field names and defaults follow Ouster's SDK documentation.
#include "drivers/ouster/metadata.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace vantage::ouster {

using Json = nlohmann::json;

namespace {

struct ProfileInfo {
  Profile profile;
  const char* name;
  bool dual;
};

constexpr std::array<ProfileInfo, 7> kProfiles{{
    {Profile::Legacy, "LEGACY", false},
    {Profile::Rng19Rfl8Sig16Nir16, "RNG19_RFL8_SIG16_NIR16", false},
    {Profile::Rng19Rfl8Sig16Nir16Dual, "RNG19_RFL8_SIG16_NIR16_DUAL", true},
    {Profile::Rng15Rfl8Nir8, "RNG15_RFL8_NIR8", false},
    {Profile::Rng15Rfl8Nir8Dual, "RNG15_RFL8_NIR8_DUAL", true},
    {Profile::FusaRng15Rfl8Nir8Dual, "FUSA_RNG15_RFL8_NIR8_DUAL", true},
    {Profile::FiveWordPixel, "FIVE_WORD_PIXEL", true},
}};

// Bytes per pixel of each profile, used to bound the packet size when validating.
int pixelBytes(Profile p) {
  switch (p) {
    case Profile::Legacy:
    case Profile::Rng19Rfl8Sig16Nir16:
      return 12;
    case Profile::Rng19Rfl8Sig16Nir16Dual:
      return 16;
    case Profile::Rng15Rfl8Nir8:
      return 4;
    case Profile::Rng15Rfl8Nir8Dual:
    case Profile::FusaRng15Rfl8Nir8Dual:
      return 8;
    case Profile::FiveWordPixel:
      return 20;
  }
  return 12;
}

// Where a field lives in each layout. Flat documents keep sensor_info, config_params and
// beam/lidar/imu intrinsics at the top level and the data format under "data_format".
enum class Section { SensorInfo, Config, DataFormat, Beam, Lidar, Imu };

const char* nestedName(Section s) {
  switch (s) {
    case Section::SensorInfo:
      return "sensor_info";
    case Section::Config:
      return "config_params";
    case Section::DataFormat:
      return "lidar_data_format";
    case Section::Beam:
      return "beam_intrinsics";
    case Section::Lidar:
      return "lidar_intrinsics";
    case Section::Imu:
      return "imu_intrinsics";
  }
  return "";
}

class Doc {
 public:
  explicit Doc(const Json& root) : root_(root) {
    for (const char* key : {"sensor_info", "config_params", "lidar_data_format", "beam_intrinsics",
                            "lidar_intrinsics", "imu_intrinsics"}) {
      if (root_.contains(key)) nested_ = true;
    }
  }
  bool nested() const { return nested_; }

  // The field, or nullptr when absent (or JSON null). Sets path to its display path.
  const Json* find(Section s, const char* key, std::string& path) const {
    const Json* parent = &root_;
    std::string prefix;
    if (nested_) {
      prefix = std::string(nestedName(s)) + ".";
      if (!root_.contains(nestedName(s))) {
        path = prefix + key;
        return nullptr;
      }
      parent = &root_.at(nestedName(s));
      if (!parent->is_object()) throw MetadataError(nestedName(s), "must be an object");
    } else if (s == Section::DataFormat) {
      prefix = "data_format.";
      if (!root_.contains("data_format")) {
        path = prefix + key;
        return nullptr;
      }
      parent = &root_.at("data_format");
      if (!parent->is_object()) throw MetadataError("data_format", "must be an object");
    }
    path = prefix + key;
    auto it = parent->find(key);
    if (it == parent->end() || it->is_null()) return nullptr;
    return &*it;
  }

  // Nested documents may repeat a config field in lidar_data_format (the measured format wins).
  const Json* findFormat(const char* key, std::string& path) const {
    if (const Json* j = find(Section::DataFormat, key, path)) return j;
    std::string alt;
    if (const Json* j = find(Section::Config, key, alt)) {
      path = alt;
      return j;
    }
    return nullptr;
  }

 private:
  const Json& root_;
  bool nested_ = false;
};

double asNumber(const Json& j, const std::string& path) {
  if (!j.is_number()) throw MetadataError(path, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw MetadataError(path, "must be finite");
  return v;
}

long long asInteger(const Json& j, const std::string& path, long long lo, long long hi) {
  if (!j.is_number()) throw MetadataError(path, "must be an integer");
  const double v = j.get<double>();
  if (!std::isfinite(v) || std::floor(v) != v) throw MetadataError(path, "must be an integer");
  if (v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
    std::ostringstream os;
    os << "value " << v << " outside [" << lo << ", " << hi << "]";
    throw MetadataError(path, os.str());
  }
  return static_cast<long long>(v);
}

std::string asString(const Json& j, const std::string& path) {
  if (j.is_string()) return j.get<std::string>();
  throw MetadataError(path, "must be a string");
}

std::vector<double> asNumberArray(const Json& j, const std::string& path) {
  if (!j.is_array()) throw MetadataError(path, "must be an array of numbers");
  std::vector<double> out;
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    out.push_back(asNumber(j[i], path + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Mat4 asTransform(const Json& j, const std::string& path) {
  const std::vector<double> v = asNumberArray(j, path);
  if (v.size() != 16) {
    throw MetadataError(path,
                        "must hold 16 numbers (row-major 4x4), has " + std::to_string(v.size()));
  }
  Mat4 m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[r * 4 + c];
  return m;
}

Json transformJson(const Mat4& m) {
  Json a = Json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(m(r, c));
  return a;
}

// "1024x10" → (1024, 10); nullopt when malformed.
std::optional<std::pair<int, int>> parseLidarMode(const std::string& mode) {
  const auto x = mode.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= mode.size()) return std::nullopt;
  const std::string a = mode.substr(0, x), b = mode.substr(x + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 5 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (!digits(a) || !digits(b)) return std::nullopt;
  const int cols = std::stoi(a), rate = std::stoi(b);
  if (cols <= 0 || rate <= 0) return std::nullopt;
  return std::make_pair(cols, rate);
}

int majorOf(const std::string& s) {
  // First "v<digits>." (or leading "<digits>.") in the string.
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool at_v = (s[i] == 'v' || s[i] == 'V');
    const bool at_start_digit = (i == 0 && s[i] >= '0' && s[i] <= '9');
    if (!at_v && !at_start_digit) continue;
    std::size_t j = at_v ? i + 1 : i;
    std::size_t k = j;
    while (k < s.size() && k - j < 4 && s[k] >= '0' && s[k] <= '9') ++k;
    if (k > j && k < s.size() && s[k] == '.') return std::stoi(s.substr(j, k - j));
  }
  return -1;
}

}  // namespace

const char* profileName(Profile p) {
  for (const auto& info : kProfiles)
    if (info.profile == p) return info.name;
  return "UNKNOWN";
}

std::optional<Profile> profileFromName(std::string_view name) {
  for (const auto& info : kProfiles)
    if (name == info.name) return info.profile;
  return std::nullopt;
}

const char* headerTypeName(HeaderType h) { return h == HeaderType::Fusa ? "FUSA" : "STANDARD"; }

std::optional<HeaderType> headerTypeFromName(std::string_view name) {
  if (name == "STANDARD") return HeaderType::Standard;
  if (name == "FUSA") return HeaderType::Fusa;
  return std::nullopt;
}

bool isDualReturn(Profile p) {
  for (const auto& info : kProfiles)
    if (info.profile == p) return info.dual;
  return false;
}

const std::vector<Profile>& allProfiles() {
  static const std::vector<Profile> all = [] {
    std::vector<Profile> v;
    for (const auto& info : kProfiles) v.push_back(info.profile);
    return v;
  }();
  return all;
}

std::uint64_t Metadata::serialNumber() const {
  if (serial.empty() || serial.size() > 13) return 0;
  std::uint64_t v = 0;
  for (char c : serial) {
    if (c < '0' || c > '9') return 0;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return v & 0xFFFFFFFFFFull;
}

int Metadata::firmwareMajor() const {
  const int m = majorOf(firmware);
  return m >= 0 ? m : majorOf(image_rev);
}

bool Metadata::footerHasCrc() const {
  if (udp_profile_lidar == Profile::Legacy) return false;
  if (udp_profile_lidar == Profile::FusaRng15Rfl8Nir8Dual || header_type == HeaderType::Fusa)
    return false;
  const int major = firmwareMajor();
  return major < 0 || major >= 3;
}

int Metadata::columnsInWindow() const {
  const int a = column_window[0], b = column_window[1];
  return a <= b ? b - a + 1 : (columns_per_frame - a) + b + 1;
}

bool Metadata::columnInWindow(int m) const {
  if (m < 0 || m >= columns_per_frame) return false;
  const int a = column_window[0], b = column_window[1];
  return a <= b ? (m >= a && m <= b) : (m >= a || m <= b);
}

double defaultLidarOriginToBeamOriginMm(const std::string& prod_line) {
  if (prod_line.rfind("OS-0-", 0) == 0) return 27.67;
  if (prod_line.rfind("OS-1-", 0) == 0) return 15.806;
  if (prod_line.rfind("OS-2-", 0) == 0) return 13.762;
  return 12.163;  // gen-1 OS-1, the only sensor whose metadata could omit it
}

Mat4 defaultLidarToSensorTransform() {
  Mat4 m = Mat4::Identity();
  m(0, 0) = -1;
  m(1, 1) = -1;
  m(2, 3) = 36.18;
  return m;
}

Mat4 defaultImuToSensorTransform() {
  Mat4 m = Mat4::Identity();
  m(0, 3) = 6.253;
  m(1, 3) = -11.775;
  m(2, 3) = 7.645;
  return m;
}

std::vector<int> defaultPixelShiftByRow(int columns_per_frame, int pixels_per_column) {
  // Ouster's gen-1 staggering: four azimuth groups, 3 columns apart per 512 columns of
  // resolution ({9,6,3,0} at 512, {18,12,6,0} at 1024, …), repeated down the column.
  const int step = 3 * std::max(1, columns_per_frame / 512);
  std::vector<int> shift(std::max(0, pixels_per_column));
  for (int r = 0; r < pixels_per_column; ++r) shift[r] = (3 - r % 4) * step;
  return shift;
}

std::string validate(const Metadata& m) {
  auto bad = [](const std::string& field, const std::string& what) { return field + ": " + what; };
  if (m.pixels_per_column < 1 || m.pixels_per_column > 256)
    return bad("pixels_per_column", std::to_string(m.pixels_per_column) + " outside [1, 256]");
  if (m.columns_per_frame < 16 || m.columns_per_frame > 8192)
    return bad("columns_per_frame", std::to_string(m.columns_per_frame) + " outside [16, 8192]");
  if (m.columns_per_packet < 1 || m.columns_per_packet > 64)
    return bad("columns_per_packet", std::to_string(m.columns_per_packet) + " outside [1, 64]");
  if (m.columns_per_frame % m.columns_per_packet != 0)
    return bad("columns_per_frame", "not a multiple of columns_per_packet");
  for (int i = 0; i < 2; ++i) {
    if (m.column_window[i] < 0 || m.column_window[i] >= m.columns_per_frame)
      return bad("column_window", std::to_string(m.column_window[i]) + " outside [0, " +
                                      std::to_string(m.columns_per_frame - 1) + "]");
  }
  if (!(m.frame_rate_hz >= 0.1 && m.frame_rate_hz <= 100))
    return bad("fps", "frame rate must be in [0.1, 100] Hz");
  const auto n = static_cast<std::size_t>(m.pixels_per_column);
  if (m.beam_altitude_angles.size() != n)
    return bad("beam_altitude_angles", "has " + std::to_string(m.beam_altitude_angles.size()) +
                                           " values for " + std::to_string(n) + " pixels");
  if (m.beam_azimuth_angles.size() != n)
    return bad("beam_azimuth_angles", "has " + std::to_string(m.beam_azimuth_angles.size()) +
                                          " values for " + std::to_string(n) + " pixels");
  for (double a : m.beam_altitude_angles)
    if (!std::isfinite(a) || std::abs(a) > 90) return bad("beam_altitude_angles", "outside ±90°");
  for (double a : m.beam_azimuth_angles)
    if (!std::isfinite(a) || std::abs(a) > 180) return bad("beam_azimuth_angles", "outside ±180°");
  if (m.pixel_shift_by_row.size() != n)
    return bad("pixel_shift_by_row", "has " + std::to_string(m.pixel_shift_by_row.size()) +
                                         " values for " + std::to_string(n) + " pixels");
  for (int s : m.pixel_shift_by_row)
    if (std::abs(s) >= m.columns_per_frame) return bad("pixel_shift_by_row", "shift too large");
  if (!std::isfinite(m.lidar_origin_to_beam_origin_mm))
    return bad("lidar_origin_to_beam_origin_mm", "must be finite");
  if (!m.beam_to_lidar_transform.allFinite()) return bad("beam_to_lidar_transform", "not finite");
  if (!m.lidar_to_sensor_transform.allFinite())
    return bad("lidar_to_sensor_transform", "not finite");
  if (!m.imu_to_sensor_transform.allFinite()) return bad("imu_to_sensor_transform", "not finite");
  if (m.udp_port_lidar < 0 || m.udp_port_lidar > 65535) return bad("udp_port_lidar", "not a port");
  if (m.udp_port_imu < 0 || m.udp_port_imu > 65535) return bad("udp_port_imu", "not a port");
  if (m.init_id > 0xFFFFFFu) return bad("initialization_id", "more than 24 bits");
  const bool legacy = m.udp_profile_lidar == Profile::Legacy;
  const long long col_bytes =
      (legacy ? 20 : 12) + static_cast<long long>(pixelBytes(m.udp_profile_lidar)) * n;
  const long long packet = (legacy ? 0 : 64) + col_bytes * m.columns_per_packet;
  if (packet > 65535)
    return bad("udp_profile_lidar",
               "packet of " + std::to_string(packet) + " bytes exceeds a UDP datagram");
  return "";
}

Metadata parseMetadata(const std::string& text) {
  Json root;
  try {
    root = Json::parse(text);
  } catch (const Json::exception& e) {
    throw MetadataError("$", std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) throw MetadataError("$", "must be a JSON object");
  const Doc doc(root);
  Metadata m;
  std::string path;

  // sensor_info
  if (const Json* j = doc.find(Section::SensorInfo, "prod_line", path))
    m.prod_line = asString(*j, path);
  if (const Json* j = doc.find(Section::SensorInfo, "prod_sn", path)) {
    if (j->is_number_unsigned() || j->is_number_integer())
      m.serial = std::to_string(asInteger(*j, path, 0, 0xFFFFFFFFFFll));
    else
      m.serial = asString(*j, path);
  }
  if (const Json* j = doc.find(Section::SensorInfo, "build_rev", path))
    m.firmware = asString(*j, path);
  if (const Json* j = doc.find(Section::SensorInfo, "image_rev", path))
    m.image_rev = asString(*j, path);
  if (const Json* j = doc.find(Section::SensorInfo, "prod_pn", path))
    m.prod_pn = asString(*j, path);
  if (const Json* j = doc.find(Section::SensorInfo, "initialization_id", path))
    m.init_id = static_cast<std::uint32_t>(asInteger(*j, path, 0, 0xFFFFFF));

  // config_params: lidar mode gives the default column count and rate.
  std::optional<std::pair<int, int>> mode;
  std::string mode_path;
  if (const Json* j = doc.find(Section::Config, "lidar_mode", mode_path)) {
    m.lidar_mode = asString(*j, mode_path);
    mode = parseLidarMode(m.lidar_mode);
    if (!mode) throw MetadataError(mode_path, "'" + m.lidar_mode + "' is not <columns>x<rate>");
  }
  if (const Json* j = doc.find(Section::Config, "udp_port_lidar", path))
    m.udp_port_lidar = static_cast<int>(asInteger(*j, path, 0, 65535));
  if (const Json* j = doc.find(Section::Config, "udp_port_imu", path))
    m.udp_port_imu = static_cast<int>(asInteger(*j, path, 0, 65535));
  if (const Json* j = doc.find(Section::Config, "udp_dest", path)) {
    m.udp_dest = asString(*j, path);
  } else if (const Json* k = doc.find(Section::Config, "udp_ip", path)) {
    m.udp_dest = asString(*k, path);
  }

  // lidar_data_format
  std::string cpf_path;
  if (const Json* j = doc.find(Section::DataFormat, "columns_per_frame", cpf_path)) {
    m.columns_per_frame = static_cast<int>(asInteger(*j, cpf_path, 16, 8192));
    if (mode && mode->first != m.columns_per_frame) {
      throw MetadataError(cpf_path, std::to_string(m.columns_per_frame) +
                                        " does not match lidar_mode '" + m.lidar_mode + "'");
    }
  } else if (mode) {
    m.columns_per_frame = mode->first;
  } else {
    throw MetadataError(mode_path, "missing (and no columns_per_frame either)");
  }
  if (!mode) m.lidar_mode = std::to_string(m.columns_per_frame) + "x10";
  m.frame_rate_hz = mode ? mode->second : 10.0;
  if (const Json* j = doc.find(Section::DataFormat, "fps", path))
    m.frame_rate_hz = asNumber(*j, path);

  if (const Json* j = doc.findFormat("columns_per_packet", path))
    m.columns_per_packet = static_cast<int>(asInteger(*j, path, 1, 64));

  std::string alt_path, az_path;
  const Json* alt = doc.find(Section::Beam, "beam_altitude_angles", alt_path);
  const Json* az = doc.find(Section::Beam, "beam_azimuth_angles", az_path);
  if (!alt) throw MetadataError(alt_path, "missing");
  if (!az) throw MetadataError(az_path, "missing");
  m.beam_altitude_angles = asNumberArray(*alt, alt_path);
  m.beam_azimuth_angles = asNumberArray(*az, az_path);

  std::string ppc_path;
  if (const Json* j = doc.find(Section::DataFormat, "pixels_per_column", ppc_path)) {
    m.pixels_per_column = static_cast<int>(asInteger(*j, ppc_path, 1, 256));
  } else {
    m.pixels_per_column = static_cast<int>(m.beam_altitude_angles.size());
    if (m.pixels_per_column < 1 || m.pixels_per_column > 256)
      throw MetadataError(
          alt_path, "needs 1 to 256 beams, has " + std::to_string(m.beam_altitude_angles.size()));
  }
  const auto n = static_cast<std::size_t>(m.pixels_per_column);
  if (m.beam_altitude_angles.size() != n)
    throw MetadataError(alt_path, "has " + std::to_string(m.beam_altitude_angles.size()) +
                                      " values, pixels_per_column is " + std::to_string(n));
  if (m.beam_azimuth_angles.size() != n)
    throw MetadataError(az_path, "has " + std::to_string(m.beam_azimuth_angles.size()) +
                                     " values, pixels_per_column is " + std::to_string(n));

  m.column_window[0] = 0;
  m.column_window[1] = m.columns_per_frame - 1;
  if (const Json* j = doc.find(Section::DataFormat, "column_window", path)) {
    const std::vector<double> w = asNumberArray(*j, path);
    if (w.size() != 2) throw MetadataError(path, "must hold two measurement ids");
    for (int i = 0; i < 2; ++i) {
      m.column_window[i] = static_cast<int>(
          asInteger((*j)[i], path + "[" + std::to_string(i) + "]", 0, m.columns_per_frame - 1));
    }
  }

  if (const Json* j = doc.find(Section::DataFormat, "pixel_shift_by_row", path)) {
    const std::vector<double> s = asNumberArray(*j, path);
    if (s.size() != n)
      throw MetadataError(
          path, "has " + std::to_string(s.size()) + " values for " + std::to_string(n) + " pixels");
    m.pixel_shift_by_row.clear();
    for (std::size_t i = 0; i < s.size(); ++i)
      m.pixel_shift_by_row.push_back(
          static_cast<int>(asInteger((*j)[i], path + "[" + std::to_string(i) + "]",
                                     -(m.columns_per_frame - 1), m.columns_per_frame - 1)));
  } else {
    m.pixel_shift_by_row = defaultPixelShiftByRow(m.columns_per_frame, m.pixels_per_column);
  }

  if (const Json* j = doc.findFormat("udp_profile_lidar", path)) {
    const std::string name = asString(*j, path);
    const auto p = profileFromName(name);
    if (!p) throw MetadataError(path, "unknown profile '" + name + "'");
    m.udp_profile_lidar = *p;
  }
  if (const Json* j = doc.findFormat("udp_profile_imu", path))
    m.udp_profile_imu = asString(*j, path);
  m.header_type = m.udp_profile_lidar == Profile::FusaRng15Rfl8Nir8Dual ? HeaderType::Fusa
                                                                        : HeaderType::Standard;
  if (const Json* j = doc.findFormat("header_type", path)) {
    const std::string name = asString(*j, path);
    const auto h = headerTypeFromName(name);
    if (!h) throw MetadataError(path, "unknown header type '" + name + "'");
    m.header_type = *h;
  }

  // intrinsics
  if (const Json* j = doc.find(Section::Beam, "lidar_origin_to_beam_origin_mm", path))
    m.lidar_origin_to_beam_origin_mm = asNumber(*j, path);
  else
    m.lidar_origin_to_beam_origin_mm = defaultLidarOriginToBeamOriginMm(m.prod_line);
  if (const Json* j = doc.find(Section::Beam, "beam_to_lidar_transform", path)) {
    m.beam_to_lidar_transform = asTransform(*j, path);
  } else {
    m.beam_to_lidar_transform = Mat4::Identity();
    m.beam_to_lidar_transform(0, 3) = m.lidar_origin_to_beam_origin_mm;
  }
  if (const Json* j = doc.find(Section::Lidar, "lidar_to_sensor_transform", path))
    m.lidar_to_sensor_transform = asTransform(*j, path);
  else
    m.lidar_to_sensor_transform = defaultLidarToSensorTransform();
  if (const Json* j = doc.find(Section::Imu, "imu_to_sensor_transform", path))
    m.imu_to_sensor_transform = asTransform(*j, path);
  else
    m.imu_to_sensor_transform = defaultImuToSensorTransform();

  const std::string problem = validate(m);
  if (!problem.empty()) {
    const auto colon = problem.find(':');
    throw MetadataError(problem.substr(0, colon), problem.substr(colon + 2));
  }
  return m;
}

Metadata loadMetadataFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw MetadataError(file, "cannot open metadata file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseMetadata(ss.str());
}

std::string toJson(const Metadata& m) {
  Json root;
  Json& si = root["sensor_info"];
  si["prod_line"] = m.prod_line;
  si["prod_sn"] = m.serial;
  si["build_rev"] = m.firmware;
  si["image_rev"] = m.image_rev;
  si["prod_pn"] = m.prod_pn;
  si["initialization_id"] = m.init_id;

  Json& cp = root["config_params"];
  cp["lidar_mode"] = m.lidar_mode;
  cp["udp_port_lidar"] = m.udp_port_lidar;
  cp["udp_port_imu"] = m.udp_port_imu;
  cp["udp_profile_lidar"] = profileName(m.udp_profile_lidar);
  cp["udp_profile_imu"] = m.udp_profile_imu;
  cp["columns_per_packet"] = m.columns_per_packet;
  if (!m.udp_dest.empty()) cp["udp_dest"] = m.udp_dest;

  Json& df = root["lidar_data_format"];
  df["columns_per_frame"] = m.columns_per_frame;
  df["columns_per_packet"] = m.columns_per_packet;
  df["pixels_per_column"] = m.pixels_per_column;
  df["column_window"] = {m.column_window[0], m.column_window[1]};
  df["pixel_shift_by_row"] = m.pixel_shift_by_row;
  df["udp_profile_lidar"] = profileName(m.udp_profile_lidar);
  df["udp_profile_imu"] = m.udp_profile_imu;
  df["header_type"] = headerTypeName(m.header_type);
  df["fps"] = m.frame_rate_hz;

  Json& bi = root["beam_intrinsics"];
  bi["beam_altitude_angles"] = m.beam_altitude_angles;
  bi["beam_azimuth_angles"] = m.beam_azimuth_angles;
  bi["lidar_origin_to_beam_origin_mm"] = m.lidar_origin_to_beam_origin_mm;
  bi["beam_to_lidar_transform"] = transformJson(m.beam_to_lidar_transform);
  root["lidar_intrinsics"]["lidar_to_sensor_transform"] =
      transformJson(m.lidar_to_sensor_transform);
  root["imu_intrinsics"]["imu_to_sensor_transform"] = transformJson(m.imu_to_sensor_transform);
  return root.dump(4);
}

Metadata makeOs1_128(int columns_per_frame, int frame_rate_hz, Profile profile) {
  if (columns_per_frame != 512 && columns_per_frame != 1024 && columns_per_frame != 2048)
    throw MetadataError("columns_per_frame", std::to_string(columns_per_frame) +
                                                 " is not an OS-1 mode (512, 1024, 2048)");
  if (frame_rate_hz != 10 && frame_rate_hz != 20)
    throw MetadataError("fps", std::to_string(frame_rate_hz) + " Hz is not an OS-1 rate (10, 20)");
  if (columns_per_frame == 2048 && frame_rate_hz == 20)
    throw MetadataError("lidar_mode", "2048x20 is not an OS-1 mode");

  Metadata m;
  m.prod_line = "OS-1-128";
  m.serial = "122300000128";
  m.firmware = "v3.1.0";
  m.image_rev = "ousteros-image-prod-bootes-v3.1.0";
  m.prod_pn = "840-103575-06";
  m.init_id = 0x52E4A1;
  m.lidar_mode = std::to_string(columns_per_frame) + "x" + std::to_string(frame_rate_hz);
  m.columns_per_frame = columns_per_frame;
  m.pixels_per_column = 128;
  m.columns_per_packet = 16;
  m.column_window[0] = 0;
  m.column_window[1] = columns_per_frame - 1;
  m.frame_rate_hz = frame_rate_hz;
  m.udp_profile_lidar = profile;
  m.header_type =
      profile == Profile::FusaRng15Rfl8Nir8Dual ? HeaderType::Fusa : HeaderType::Standard;

  // Beams evenly spaced over the OS-1-128's 42.9° vertical field (+21.0° … −21.9°), four
  // azimuth groups ±4.2° / ±1.4° around the encoder angle as on the real sensor.
  constexpr double kTop = 21.0, kBottom = -21.9;
  constexpr double kAzimuth[4] = {4.2, 1.4, -1.4, -4.2};
  m.beam_altitude_angles.resize(128);
  m.beam_azimuth_angles.resize(128);
  m.pixel_shift_by_row.resize(128);
  for (int r = 0; r < 128; ++r) {
    m.beam_altitude_angles[r] = kTop + (kBottom - kTop) * r / 127.0;
    m.beam_azimuth_angles[r] = kAzimuth[r % 4];
    // A beam aimed az degrees ahead of the encoder sees the image column az·W/360 later.
    m.pixel_shift_by_row[r] =
        static_cast<int>(std::lround(kAzimuth[r % 4] * columns_per_frame / 360.0));
  }
  m.lidar_origin_to_beam_origin_mm = 15.806;
  m.beam_to_lidar_transform = Mat4::Identity();
  m.beam_to_lidar_transform(0, 3) = m.lidar_origin_to_beam_origin_mm;
  m.lidar_to_sensor_transform = defaultLidarToSensorTransform();
  m.imu_to_sensor_transform = defaultImuToSensorTransform();
  return m;
}

}  // namespace vantage::ouster
