// Typed, strict JSON field reading with errors that name the file and the field (json_fields.h).
#include "util/json_fields.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "util/error.h"

namespace plenillum {

using nlohmann::json;

namespace {

// Levenshtein distance, for "did you mean" on an unknown key.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

JsonFields::JsonFields(const json& j, std::string source, std::string path)
    : j_(j), source_(std::move(source)), path_(std::move(path)) {
  if (j_.is_object()) return;
  if (path_.empty()) throw Error(source_ + ": must be a JSON object");
  fail(path_, "must be a JSON object");
}

void JsonFields::fail(const std::string& field, const std::string& what) const {
  throw Error(source_ + ": field \"" + field + "\" " + what);
}

std::string JsonFields::field(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool JsonFields::has(const std::string& key) const {
  known_.insert(key);
  return j_.contains(key) && !j_.at(key).is_null();
}

const json& JsonFields::need(const std::string& key, const std::string& expected) const {
  known_.insert(key);
  if (!j_.contains(key)) fail(field(key), "is missing (it " + expected + ")");
  return j_.at(key);
}

int JsonFields::integer(const std::string& key, int lo, int hi, const std::string& expected) const {
  const json& v = need(key, expected);
  if (!v.is_number_integer()) fail(field(key), expected);
  if (v.is_number_unsigned() && v.get<unsigned long long>() > (unsigned long long)hi)
    fail(field(key), expected);
  long long n = v.get<long long>();
  if (n < lo || n > hi) fail(field(key), expected);
  return static_cast<int>(n);
}

double JsonFields::number(const std::string& key, const std::string& expected) const {
  const json& v = need(key, expected);
  if (!v.is_number() || !std::isfinite(v.get<double>())) fail(field(key), expected);
  return v.get<double>();
}

double JsonFields::number_or(const std::string& key, double fallback, double lo, double hi) const {
  if (!has(key)) return fallback;
  const std::string expected = "must be a number in [" + format_number(lo) + ", " +
                               format_number(hi) + "]";
  double v = number(key, expected);
  if (v < lo || v > hi) fail(field(key), expected);
  return v;
}

std::string JsonFields::string(const std::string& key, bool allow_empty) const {
  std::string expected = allow_empty ? "must be a string" : "must be a non-empty string";
  const json& v = need(key, expected);
  if (!v.is_string() || (!allow_empty && v.get<std::string>().empty())) fail(field(key), expected);
  return v.get<std::string>();
}

bool JsonFields::boolean(const std::string& key) const {
  const json& v = need(key, "must be true or false");
  if (!v.is_boolean()) fail(field(key), "must be true or false");
  return v.get<bool>();
}

std::array<double, 3> JsonFields::array3(const std::string& key) const {
  const char* expected = "must be an array of 3 finite numbers";
  const json& v = need(key, expected);
  if (!v.is_array() || v.size() != 3) fail(field(key), expected);
  for (const json& e : v)
    if (!e.is_number() || !std::isfinite(e.get<double>())) fail(field(key), expected);
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

JsonFields JsonFields::object(const std::string& key) const {
  return JsonFields(need(key, "must be a JSON object"), source_, field(key));
}

void JsonFields::allow(std::initializer_list<const char*> keys) const {
  for (const char* k : keys) known_.insert(k);
}

void JsonFields::reject_unknown() const {
  for (const auto& [key, value] : j_.items()) {
    if (known_.count(key)) continue;
    std::string what = "is not a field this reader knows";
    const std::string* nearest = nullptr;
    size_t best = std::max<size_t>(2, key.size() / 3) + 1;
    for (const std::string& k : known_)
      if (size_t d = edit_distance(key, k); d < best) best = d, nearest = &k;
    if (nearest) what += " (did you mean \"" + *nearest + "\"?)";
    std::string list;
    for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
    fail(field(key), what + "; known here: " + list);
  }
}

}  // namespace plenillum
