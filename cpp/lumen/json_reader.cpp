#include "json_reader.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "errors.h"

namespace lumen {

static const char* type_name(const nlohmann::json& j) {
  if (j.is_null()) return "null";
  if (j.is_boolean()) return "a boolean";
  if (j.is_number()) return "a number";
  if (j.is_string()) return "a string";
  if (j.is_array()) return "a list";
  return "an object";
}

std::string show_number(double x) {
  // The fewest digits (6 at least) that read back as x, as a float where x is one (a value the
  // core computed in float): a roughness of 1.0000001 is not "1", and 1e-33f not 1.00000002e-33.
  const bool single = double(float(x)) == x;
  std::string shown;
  for (int digits = 6; digits <= 17; ++digits) {
    std::ostringstream s;
    s.precision(digits);
    s << x;
    shown = s.str();
    const char* text = shown.c_str();
    if (!std::isfinite(x) || (single ? double(std::strtof(text, nullptr)) : std::strtod(text, nullptr)) == x) break;
  }
  return shown;
}

std::string show_text(const std::string& text) {
  std::string shown = text.size() <= 80 ? text : text.substr(0, 80) + "... (" + std::to_string(text.size()) + " bytes)";
  // (a NUL as \0: a message is a C string on its way out, and would end there)
  for (size_t at = shown.find('\0'); at != std::string::npos; at = shown.find('\0', at + 2)) shown.replace(at, 1, "\\0");
  return shown;
}

void JsonField::fail(const std::string& problem) const {
  throw SceneError(*source_ + ": " + (path_.empty() ? "(top level)" : path_) + ": " + problem);
}

void JsonField::require_object() const {
  if (!j_->is_object()) fail(std::string("must be an object, got ") + type_name(*j_));
}

std::optional<JsonField> JsonField::find(const std::string& key) const {
  require_object();
  auto it = j_->find(key);
  if (it == j_->end()) return std::nullopt;
  return JsonField(*it, path_.empty() ? key : path_ + "." + key, *source_);
}

JsonField JsonField::at(const std::string& key) const {
  auto f = find(key);
  if (!f)
    throw SceneError(*source_ + ": " + (path_.empty() ? std::string(key) : path_ + "." + key) +
                     ": missing (a required key)");
  return *f;
}

size_t JsonField::size() const {
  if (!j_->is_array()) fail(std::string("must be a list, got ") + type_name(*j_));
  return j_->size();
}

JsonField JsonField::operator[](size_t i) const {
  if (i >= size()) fail("index " + std::to_string(i) + " out of range");
  return JsonField((*j_)[i], path_ + "[" + std::to_string(i) + "]", *source_);
}

std::vector<std::string> JsonField::keys() const {
  require_object();
  std::vector<std::string> out;
  for (auto it = j_->begin(); it != j_->end(); ++it) out.push_back(it.key());
  return out;
}

double JsonField::number() const {
  if (!j_->is_number() || j_->is_boolean())
    fail(std::string("must be a number, got ") + type_name(*j_));
  double x = j_->get<double>();
  if (!std::isfinite(x)) fail("must be a finite number, got " + show_number(x));
  // Magnitudes beyond float range become Inf in the renderer: refuse them here.
  if (std::fabs(x) > 1e30) fail("magnitude " + show_number(x) + " is out of range (|x| ≤ 1e30)");
  return x;
}

double JsonField::number_in(double lo, double hi) const {
  double x = number();
  if (x < lo || x > hi) fail("must be in [" + show_number(lo) + ", " + show_number(hi) + "], got " + show_number(x));
  return x;
}

double JsonField::positive() const {
  double x = number();
  if (!(x > 0.0)) fail("must be > 0, got " + show_number(x));
  return x;
}

long long JsonField::integer(long long lo, long long hi) const {
  double x = number();
  if (std::floor(x) != x) fail("must be an integer, got " + show_number(x));
  if (x < double(lo) || x > double(hi))
    fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + show_number(x));
  return static_cast<long long>(x);
}

bool JsonField::boolean() const {
  if (!j_->is_boolean()) fail(std::string("must be true or false, got ") + type_name(*j_));
  return j_->get<bool>();
}

std::string JsonField::string() const {
  if (!j_->is_string()) fail(std::string("must be a string, got ") + type_name(*j_));
  std::string s = j_->get<std::string>();
  // (a file name would be read up to it, and a message cut there)
  if (s.find('\0') != std::string::npos) fail("must not contain a NUL character");
  return s;
}

std::string JsonField::one_of(std::initializer_list<const char*> choices) const {
  std::string s = string();
  std::string list;
  for (const char* c : choices) {
    if (s == c) return s;
    list += std::string(list.empty() ? "" : ", ") + "\"" + c + "\"";
  }
  fail("unknown value \"" + show_text(s) + "\" (expected one of " + list + ")");
}

std::vector<double> JsonField::numbers(size_t n) const {
  if (size() != n)
    fail("must be a list of " + std::to_string(n) + " numbers, got " + std::to_string(size()) +
         " items");
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) out.push_back((*this)[i].number());
  return out;
}

vec3 JsonField::vec3_any() const {
  auto v = numbers(3);
  // Positions and directions: beyond 1e15 their squares leave float's range in the renderer.
  for (size_t i = 0; i < 3; ++i)
    if (std::fabs(v[i]) > 1e15) (*this)[i].fail("magnitude " + show_number(v[i]) + " is out of range (|x| ≤ 1e15)");
  return vec3(float(v[0]), float(v[1]), float(v[2]));
}

rgb JsonField::colour() const {
  if (j_->is_number() && !j_->is_boolean()) {
    double x = number();
    if (x < 0.0) fail("must be ≥ 0, got " + show_number(x));
    return rgb(float(x));
  }
  auto v = numbers(3);
  for (size_t i = 0; i < 3; ++i)
    if (v[i] < 0.0) (*this)[i].fail("must be ≥ 0, got " + show_number(v[i]));
  return rgb(float(v[0]), float(v[1]), float(v[2]));
}

void JsonField::warn_unknown_keys(std::initializer_list<const char*> known,
                                  std::vector<std::string>& warnings) const {
  for (const std::string& k : keys()) {
    bool ok = false;
    for (const char* c : known) ok = ok || k == c;
    if (!ok)
      warnings.push_back(*source_ + ": " + (path_.empty() ? "" : path_ + ".") + show_text(k) +
                         ": unknown key, ignored");
  }
}

}  // namespace lumen
