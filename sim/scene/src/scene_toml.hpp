// Strict reading of TOML tables for the scene files: every read marks its key as known, so that a table
// can reject the keys nobody read (a typo must not be silently ignored), and every error names the file,
// the line, the table, the key, the bad value and what was expected.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "debrislab/sim/scene.hpp"
#include "debrislab/sim/scene_file.hpp"

namespace debrislab::sim::detail {

/// The accepted interval of a number and how to say it in a message ("a positive length in metres").
struct NumberRule {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;
  const char* expected = "a finite number";

  bool accepts(double value) const;
};

/// Rules used by both scene kinds.
namespace rules {
inline constexpr NumberRule any_number{};
inline constexpr NumberRule positive_length{0.0, std::numeric_limits<double>::infinity(), false, true,
                                            "a positive length in metres"};
inline constexpr NumberRule non_negative_length{0.0, std::numeric_limits<double>::infinity(), true, true,
                                                "a length in metres, zero or more"};
inline constexpr NumberRule positive_time{0.0, std::numeric_limits<double>::infinity(), false, true,
                                          "a positive time in seconds"};
inline constexpr NumberRule non_negative_time{0.0, std::numeric_limits<double>::infinity(), true, true,
                                              "a time in seconds, zero or more"};
inline constexpr NumberRule positive_rate{0.0, std::numeric_limits<double>::infinity(), false, true,
                                          "a positive rate in frames per second"};
inline constexpr NumberRule density{0.0, std::numeric_limits<double>::infinity(), false, true,
                                    "a positive density in kg/m^3"};
inline constexpr NumberRule modulus{0.0, std::numeric_limits<double>::infinity(), false, true,
                                    "a positive contact modulus in Pa"};
inline constexpr NumberRule positive_ratio{0.0, std::numeric_limits<double>::infinity(), false, true,
                                           "a positive ratio"};
inline constexpr NumberRule damping_ratio{0.0, 1.0, true, false, "a critical damping ratio in [0, 1)"};
inline constexpr NumberRule friction{0.0, std::numeric_limits<double>::infinity(), true, true,
                                     "a friction coefficient, zero or more"};
inline constexpr NumberRule safety_factor{0.0, 1.0, false, true, "a safety factor in (0, 1]"};
inline constexpr NumberRule local_damping{0.0, 1.0, true, false, "a local damping coefficient in [0, 1)"};
inline constexpr NumberRule positive_scale{0.0, std::numeric_limits<double>::infinity(), false, true,
                                           "a positive scale factor"};
}  // namespace rules

/// Formats a TOML value as it would appear in the file (strings quoted, arrays in brackets).
std::string describe_value(const toml::node& value);

/// One TOML table being read. `context` names it in messages: "[simulation]", "[[particle]] #3".
class TableReader {
 public:
  TableReader(const toml::table& table, std::string context, const std::string& path);

  bool has(std::string_view key) const;
  /// The node under `key` (marked as read), or nullptr.
  const toml::node* node(std::string_view key);

  double number(std::string_view key, const NumberRule& rule);
  double number_or(std::string_view key, double fallback, const NumberRule& rule);
  std::optional<double> optional_number(std::string_view key, const NumberRule& rule);
  std::int64_t integer_or(std::string_view key, std::int64_t fallback, std::int64_t min, std::int64_t max,
                          const char* expected);
  std::string string(std::string_view key, const char* expected);
  std::string string_or(std::string_view key, std::string fallback, const char* expected);
  /// An array of three numbers; `expected` says what it is ("a position [x, y, z] in metres").
  Vec3 vec3(std::string_view key, const char* expected);
  Vec3 vec3_or(std::string_view key, const Vec3& fallback, const char* expected);
  /// An array of `count` arrays of three numbers (triangle corners).
  std::vector<Vec3> vec3_list(std::string_view key, std::size_t count, const char* expected);
  /// An array of `count` numbers (count 0: any length).
  std::vector<double> numbers(std::string_view key, std::size_t count, const NumberRule& rule);
  std::vector<std::string> strings(std::string_view key, const char* expected);
  /// A sub-table under `key`, or nullopt when absent (a non-table value is an error).
  std::optional<TableReader> table(std::string_view key);
  /// The tables of an array of tables `[[key]]` (empty when absent).
  std::vector<TableReader> array_of_tables(std::string_view key, std::string_view context_name);

  /// Throws InputError naming the first key that no read asked for.
  void reject_unknown_keys() const;

  /// Throws InputError "<file>:<line of key>: <context> key '<key>' = <value>: expected <expected>".
  [[noreturn]] void fail_value(std::string_view key, std::string_view expected) const;
  /// Throws InputError "<file>:<line of the table>: <context>: <message>".
  [[noreturn]] void fail(std::string_view message) const;
  /// Throws InputError "<file>:<line of key>: <context> key '<key>': <message>".
  [[noreturn]] void fail_key(std::string_view key, std::string_view message) const;

  int line() const;
  int line_of(std::string_view key) const;
  /// "<file>:<line of key>", or the command-line override that set the key's value.
  std::string location_of(std::string_view key) const;
  const std::string& context() const { return context_; }
  const std::string& path() const { return *path_; }

 private:
  const toml::table* table_;
  std::string context_;
  const std::string* path_;
  std::set<std::string, std::less<>> read_;
};

/// The key `key` naming what becomes of a particle that leaves the domain: "stop" or "delete".
LostParticles read_lost_particles(TableReader& table, std::string_view key, LostParticles fallback);

/// True when a triangle's area is negligible against its longest edge squared (no contact normal).
bool is_degenerate_triangle(const Triangle& triangle);

/// Parses TOML text, turning toml++'s syntax errors into InputError with the file and line, then applies the
/// command line's overrides (SceneOverrides). Values an override set carry it as their source, so that a
/// message about one names the override instead of a line of the file.
toml::table parse_toml(std::string_view text, const std::string& path, const SceneOverrides& overrides = {});

/// The scene text a run records: `text` itself without overrides, else `root` written out as TOML after a
/// comment naming the file and the overrides.
std::string scene_text_after(std::string_view text, const std::string& path, const SceneOverrides& overrides,
                             const toml::table& root);

/// Reads a whole file; a missing or unreadable file is an InputError naming it.
std::string read_text_file(const std::string& path, std::string_view what);

/// Resolves `relative` against the folder of `scene_path` (absolute paths are kept).
std::string resolve_relative(const std::string& scene_path, const std::string& relative);

}  // namespace debrislab::sim::detail
