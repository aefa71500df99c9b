#include "ies_profile.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../errors.h"
#include "../json_reader.h"

namespace lumen {

namespace {

// The numbers after the keyword lines, with the line each came from (for messages).
struct Numbers {
  std::vector<double> values;
  std::vector<int> lines;
  size_t next = 0;
  const std::string& where;

  double take(const char* what) {
    if (next >= values.size())
      throw SceneError(where + ": the file ends before " + what);
    return values[next++];
  }
  int line() const { return next < lines.size() ? lines[next] : (lines.empty() ? 0 : lines.back()); }
  int take_count(const char* what, int lo, int hi) {
    int l = line();
    double x = take(what);
    if (std::floor(x) != x || x < lo || x > hi)
      throw SceneError(where + ": line " + std::to_string(l) + ": " + what + " must be an integer in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "], got " + show_number(x));
    return int(x);
  }
};

}  // namespace

IesProfile parse_ies(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool tilt_seen = false, tilt_include = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line.rfind("TILT=", 0) == 0) {
      std::string tilt = line.substr(5);
      while (!tilt.empty() && tilt.front() == ' ') tilt.erase(tilt.begin());
      if (tilt == "INCLUDE") tilt_include = true;
      else if (tilt != "NONE")
        throw SceneError(where + ": line " + std::to_string(line_no) + ": TILT=" + tilt +
                         " (a separate tilt file) is not supported; use TILT=NONE or TILT=INCLUDE");
      tilt_seen = true;
      break;
    }
  }
  if (!tilt_seen) throw SceneError(where + ": not an IES LM-63 file (no TILT= line)");
  Numbers nums{{}, {}, 0, where};
  while (std::getline(in, line)) {
    ++line_no;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::string token;
    while (ls >> token) {
      char* end = nullptr;
      double x = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0' || !std::isfinite(x))
        throw SceneError(where + ": line " + std::to_string(line_no) + ": \"" + token + "\" is not a number");
      nums.values.push_back(x);
      nums.lines.push_back(line_no);
    }
  }
  if (tilt_include) {  // lamp-to-luminaire geometry, then pairs of angles and factors: skipped
    nums.take("the tilt geometry");
    int pairs = nums.take_count("the number of tilt angles", 0, 10000);
    for (int i = 0; i < 2 * pairs; ++i) nums.take("the tilt table");
  }
  nums.take("the number of lamps");
  nums.take("the lumens per lamp");
  int l = nums.line();
  double multiplier = nums.take("the candela multiplier");
  if (!(multiplier > 0.0)) throw SceneError(where + ": line " + std::to_string(l) + ": the candela multiplier must be > 0");
  int nv = nums.take_count("the number of vertical angles", 1, 100000);
  int nh = nums.take_count("the number of horizontal angles", 1, 100000);
  if (size_t(nv) * size_t(nh) > nums.values.size())  // a table larger than the file holds
    throw SceneError(where + ": " + std::to_string(nv) + " x " + std::to_string(nh) +
                     " candela values announced, the file has only " + std::to_string(nums.values.size()) + " numbers");
  l = nums.line();
  int type = nums.take_count("the photometric type", 1, 3);
  if (type != 1)
    throw SceneError(where + ": line " + std::to_string(l) + ": photometric type " + std::to_string(type) +
                     " (B or A) is not supported, only type C (1)");
  nums.take_count("the units type", 1, 2);
  for (const char* what : {"the width", "the length", "the height"}) nums.take(what);
  l = nums.line();
  double ballast = nums.take("the ballast factor");
  if (!(ballast > 0.0)) throw SceneError(where + ": line " + std::to_string(l) + ": the ballast factor must be > 0");
  multiplier *= ballast;  // LM-63: the candela values are for a ballast factor of 1
  nums.take("the future-use field");
  nums.take("the input watts");
  IesProfile p;
  auto angles = [&](int n, std::vector<float>& out, const char* what, double lo, double hi) {
    for (int i = 0; i < n; ++i) {
      int li = nums.line();
      double a = nums.take(what);
      if (a < lo || a > hi || (!out.empty() && a <= out.back()))
        throw SceneError(where + ": line " + std::to_string(li) + ": " + what + " must ascend within [" +
                         std::to_string(int(lo)) + ", " + std::to_string(int(hi)) + "], got " + std::to_string(a));
      out.push_back(float(a));
    }
  };
  angles(nv, p.vertical_deg, "vertical angles", 0.0, 180.0);
  angles(nh, p.horizontal_deg, "horizontal angles", 0.0, 360.0);
  const float h0 = p.horizontal_deg.front(), h1 = p.horizontal_deg.back();
  if (!(h0 == 0.0f || (h0 == 90.0f && h1 == 270.0f)))
    throw SceneError(where + ": the horizontal angles must start at 0 (or run from 90 to 270)");
  for (size_t i = 0; i < size_t(nv) * size_t(nh); ++i) {
    int li = nums.line();
    double c = nums.take("the candela values");
    if (c < 0.0) throw SceneError(where + ": line " + std::to_string(li) + ": a candela value is negative");
    // (times the multiplier, in float: a value past 1e30 cd would overflow the lighting to inf)
    if (!(c * multiplier <= 1e30))
      throw SceneError(where + ": line " + std::to_string(li) + ": a candela value times the multiplier is " +
                       show_number(c * multiplier) + ", above 1e30 cd");
    p.candela.push_back(float(c * multiplier));
  }
  if (nums.next != nums.values.size())
    throw SceneError(where + ": line " + std::to_string(nums.line()) + ": " +
                     std::to_string(nums.values.size() - nums.next) + " numbers after the candela table");
  // LM-63 type C: the last angle states the symmetry (0: about the axis, 90: quadrants, 180:
  // bilateral) or the table is complete (beyond 180, up to 360).
  if (h0 == 0.0f && !(h1 == 0.0f || h1 == 90.0f || h1 == 180.0f || h1 > 180.0f))
    throw SceneError(where + ": the last horizontal angle must be 0, 90, 180 or beyond 180 (LM-63), got " +
                     std::to_string(h1));
  p.max_candela = *std::max_element(p.candela.begin(), p.candela.end());
  return p;
}

IesProfile load_ies(const std::string& path, const std::string& where) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw SceneError(where + ": cannot open \"" + path + "\"");
  if (!std::filesystem::is_regular_file(path, ec))
    throw SceneError(where + ": \"" + path + "\" is not a regular file");
  if (std::filesystem::file_size(path, ec) > (64u << 20))
    throw SceneError(where + ": \"" + path + "\" is larger than 64 MB: not a photometric file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SceneError(where + ": cannot open \"" + path + "\"");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_ies(ss.str(), where + ": \"" + path + "\"");
}

// Index i and weight t with a[i] ≤ x ≤ a[i+1], clamped at the ends.
static void bracket(const std::vector<float>& a, float x, size_t& i, float& t) {
  if (a.size() == 1 || x <= a.front()) { i = 0; t = 0.0f; return; }
  if (x >= a.back()) { i = a.size() - 2; t = 1.0f; return; }
  i = size_t(std::upper_bound(a.begin(), a.end(), x) - a.begin()) - 1;
  t = (x - a[i]) / (a[i + 1] - a[i]);
}

float IesProfile::intensity(float theta, float phi) const {
  // Fold φ into the range the file covers (its symmetry).
  phi = std::fmod(std::fmod(phi, 360.0f) + 360.0f, 360.0f);
  const float last = horizontal_deg.back();
  if (last == 0.0f) phi = 0.0f;                                   // symmetric about the axis
  else if (last == 90.0f) { phi = std::fmod(phi, 180.0f); if (phi > 90.0f) phi = 180.0f - phi; }  // quadrants
  else if (last == 180.0f && phi > 180.0f) phi = 360.0f - phi;    // bilateral
  else if (horizontal_deg.front() == 90.0f && (phi < 90.0f || phi > 270.0f))  // symmetric about 90-270
    phi = phi < 90.0f ? 180.0f - phi : 540.0f - phi;
  const size_t nv = vertical_deg.size();
  size_t iv, ih;
  float tv, th;
  bracket(vertical_deg, theta, iv, tv);
  if (theta > vertical_deg.back() || theta < vertical_deg.front()) return 0.0f;  // outside the data: dark
  if (last > 180.0f && last < 360.0f && phi > last) {  // a complete table that stops short of 360°
    const float t = (phi - last) / (360.0f - last);
    bracket(vertical_deg, theta, iv, tv);
    const size_t n = horizontal_deg.size() - 1, iv1 = nv > 1 ? iv + 1 : iv;
    float a = candela[n * nv + iv] + tv * (candela[n * nv + iv1] - candela[n * nv + iv]);
    float b = candela[iv] + tv * (candela[iv1] - candela[iv]);
    return a + t * (b - a);
  }
  bracket(horizontal_deg, phi, ih, th);
  auto at = [&](size_t h, size_t v) {
    return candela[std::min(h, horizontal_deg.size() - 1) * nv + std::min(v, nv - 1)];
  };
  size_t iv1 = nv > 1 ? iv + 1 : iv, ih1 = horizontal_deg.size() > 1 ? ih + 1 : ih;
  float a = at(ih, iv) + tv * (at(ih, iv1) - at(ih, iv));
  float b = at(ih1, iv) + tv * (at(ih1, iv1) - at(ih1, iv));
  return a + th * (b - a);
}

}  // namespace lumen
