#pragma once
/// \file Strict reading of JSON objects with JSON-pointer paths in every error.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hmps::io {

/// Bad input: `path` is the JSON pointer of the offending value ("" for the whole document).
class InputError : public std::runtime_error {
 public:
  InputError(std::string path, const std::string& message)
      : std::runtime_error((path.empty() ? std::string("/") : path) + ": " + message),
        path_(std::move(path)) {}
  /// JSON pointer of the offending value.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// A JSON object being read: typed getters record the keys they read; finish() rejects the
/// keys nobody asked for.
class ObjectReader {
 public:
  /// Wraps `value` found at `path`; throws unless it is an object.
  ObjectReader(const nlohmann::json& value, std::string path);
  /// Path of a member.
  std::string at(const std::string& key) const { return path_ + "/" + key; }
  /// Whether the member exists (and marks it as known).
  bool has(const std::string& key);
  /// The raw member, or nullptr when absent (and marks it as known).
  const nlohmann::json* get(const std::string& key);
  /// A required number.
  double number(const std::string& key);
  /// An optional number with a default.
  double number(const std::string& key, double fallback);
  /// An optional number without a default.
  std::optional<double> optional_number(const std::string& key);
  /// An optional non-negative integer with a default.
  long integer(const std::string& key, long fallback);
  /// An optional string with a default; `choices` (if not empty) lists the allowed values.
  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& choices = {});
  /// A required array of 3 numbers.
  Eigen::Vector3d vector3(const std::string& key);
  /// A required array (possibly empty).
  const nlohmann::json& array(const std::string& key);
  /// Throws for the first member that no getter asked for.
  void finish() const;

 private:
  const nlohmann::json& value_;
  std::string path_;
  std::set<std::string> known_;
};

/// `value` as JSON text (indent as nlohmann's dump); bytes that are not UTF-8 (a file name, say)
/// become U+FFFD instead of throwing.
std::string json_text(const nlohmann::json& value, int indent = -1);

/// A name for a body, support or load case: 1–100 characters, none of them a control character
/// or one of " < > & \ /; throws InputError at `path` otherwise.
void check_name(const std::string& name, const std::string& path);

/// `text` with every byte outside printable ASCII and every character check_name refuses
/// replaced by '_' (a default name made from a file name).
std::string safe_name(const std::string& text);

/// Throws InputError at `path` when the array `value` has more than `most` entries (each entry
/// costs a pass over the particles: the count bounds the work).
void check_count(const nlohmann::json& value, std::size_t most, const std::string& path);

/// Deepest nesting of arrays and objects read (the formats need 6).
constexpr std::size_t kMaxJsonDepth = 64;

/// Largest JSON input read [bytes] (a domain is a few kB).
constexpr std::uintmax_t kMaxJsonBytes = std::uintmax_t(16) << 20;

/// Reads a regular file of at most kMaxJsonBytes as JSON (comments allowed); throws InputError
/// for unreadable, oversized or non-regular files, syntax errors (with the byte position) and
/// numbers beyond the range of a double.
nlohmann::json read_json_file(const std::string& file);

/// Parses `text` (at most kMaxJsonBytes) as read_json_file parses a file's content; `file` names
/// the source in messages (a file name, or e.g. "the dict passed to hmps.load_domain").
nlohmann::json parse_json_text(const std::string& text, const std::string& file);

}  // namespace hmps::io
