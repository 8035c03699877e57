// JsonFields: the one reader of typed fields out of a JSON object, for every file plenillum reads
// (capture manifests, light-field indexes, lights). Errors name the source and the dotted path
// of the field: `scene/manifest.json: field "grid.n_theta" must be a positive integer`. Strict:
// reject_unknown() refuses any key no reader asked about, so a misspelt optional field
// ("intesity") is an error naming it, never silently the default.
#pragma once

#include <array>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace plenillum {

class JsonFields {
 public:
  // `source` names the file (and, for lists, the element: "lights.json: light 2"); `path` is the
  // dotted path of this object inside it ("" at the top). Throws if `j` is not an object.
  JsonFields(const nlohmann::json& j, std::string source, std::string path = "");

  // Throws Error `<source>: field "<field>" <what>`; `field` is a full path (see field()).
  [[noreturn]] void fail(const std::string& field, const std::string& what) const;
  std::string field(const std::string& key) const;  // path.key

  // Present and not null. Asking marks the key as known (see reject_unknown).
  bool has(const std::string& key) const;
  // The value, or an Error "is missing (it <expected>)".
  const nlohmann::json& need(const std::string& key, const std::string& expected) const;

  int integer(const std::string& key, int lo, int hi, const std::string& expected) const;
  double number(const std::string& key, const std::string& expected) const;  // finite
  // A finite number in [lo, hi], or `fallback` when the key is absent.
  double number_or(const std::string& key, double fallback, double lo, double hi) const;
  std::string string(const std::string& key, bool allow_empty = true) const;
  bool boolean(const std::string& key) const;
  std::array<double, 3> array3(const std::string& key) const;  // 3 finite numbers
  template <class V>
  V vec3(const std::string& key) const {
    const std::array<double, 3> a = array3(key);
    return V{a[0], a[1], a[2]};
  }
  JsonFields object(const std::string& key) const;

  // Keys that are valid here but need no reading (derived values written for other readers).
  void allow(std::initializer_list<const char*> keys) const;
  // Throws Error naming the first key nobody asked about, with the nearest known key if one is
  // close ("did you mean").
  void reject_unknown() const;

  const nlohmann::json& raw() const { return j_; }
  const std::string& source() const { return source_; }

 private:
  const nlohmann::json& j_;
  std::string source_, path_;
  mutable std::set<std::string> known_;
};

}  // namespace plenillum
