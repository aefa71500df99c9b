// Typed access to a JSON document that knows where it is: every error names the source file and
// the JSON path of the field ("scene.json: objects[3].radius: must be > 0, got -1").
#pragma once
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "types.h"

namespace lumen {

// How messages show what they quote: a number as %g does (1e+39, 2.5, not std::to_string's
// 40 digits or 2.500000), a text cut to its first 80 characters (a 50 MB string is not echoed).
std::string show_number(double x);
std::string show_text(const std::string& text);

class JsonField {
 public:
  JsonField(const nlohmann::json& value, std::string path, const std::string& source)
      : j_(&value), path_(std::move(path)), source_(&source) {}

  const std::string& path() const { return path_; }
  // "source: path", the prefix of this field's messages.
  std::string source_prefix() const { return *source_ + ": " + path_; }
  const nlohmann::json& json() const { return *j_; }
  [[noreturn]] void fail(const std::string& problem) const;

  // Object access: `at` requires the key, `find` returns nothing when it is absent.
  // (keys as std::string: a key may hold a NUL, which a C string would cut)
  JsonField at(const std::string& key) const;
  std::optional<JsonField> find(const std::string& key) const;
  bool has(const std::string& key) const { return find(key).has_value(); }
  // Array access.
  size_t size() const;  // requires an array
  JsonField operator[](size_t i) const;
  std::vector<std::string> keys() const;  // requires an object

  // Scalars, each checked for type and finiteness.
  double number() const;
  double number_in(double lo, double hi) const;  // lo ≤ x ≤ hi
  double positive() const;                       // x > 0
  long long integer(long long lo, long long hi) const;
  bool boolean() const;
  std::string string() const;
  std::string one_of(std::initializer_list<const char*> choices) const;
  vec3 vec3_any() const;                        // [x, y, z]
  rgb colour() const;                           // [r, g, b] ≥ 0, or a single number ≥ 0
  std::vector<double> numbers(size_t n) const;  // exactly n numbers

  // Adds a warning for each key not in `known` (a typo should not pass silently).
  void warn_unknown_keys(std::initializer_list<const char*> known,
                         std::vector<std::string>& warnings) const;

 private:
  void require_object() const;
  const nlohmann::json* j_;
  std::string path_;
  const std::string* source_;
};

}  // namespace lumen
