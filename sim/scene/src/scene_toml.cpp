#include "scene_toml.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"

namespace debrislab::sim::detail {

// The source name of a value a command-line override set: "--set KEY=VALUE".
constexpr std::string_view kOverrideSource = "--set ";

bool NumberRule::accepts(double value) const {
  if (!std::isfinite(value)) return false;
  const bool above = min_inclusive ? value >= min : value > min;
  const bool below = max_inclusive ? value <= max : value < max;
  return above && below;
}

namespace {

/// The shortest text that reads back as `value`, written as a TOML float ("0.2", "-1.0", "1e-05").
std::string describe_float(double value) {
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // 'n': inf and nan
  return text;
}

std::string describe_node(const toml::node& value) {
  if (value.is_table()) return "a table";
  if (const auto* real = value.as_floating_point()) return describe_float(real->get());
  if (const auto* array = value.as_array()) {
    std::string text = "[";
    for (std::size_t i = 0; i < array->size(); ++i) {
      text += (i == 0 ? " " : ", ") + describe_node(*array->get(i));
    }
    return text + (array->empty() ? "]" : " ]");
  }
  std::ostringstream out;
  value.visit([&out](const auto& node) { out << node; });
  return out.str();
}

}  // namespace

std::string describe_value(const toml::node& value) {
  std::string text = describe_node(value);
  // A long array would drown the message; its start is enough to find it in the file.
  constexpr std::size_t max_length = 80;
  if (text.size() > max_length) text = text.substr(0, max_length) + " ...";
  return text;
}

namespace {

const char* type_name(const toml::node& value) {
  switch (value.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::table:
      return "a table";
    default:
      return "a date or time";
  }
}

std::optional<double> as_number(const toml::node& value) {
  if (const auto* integer = value.as_integer()) return static_cast<double>(integer->get());
  if (const auto* real = value.as_floating_point()) return real->get();
  return std::nullopt;
}

}  // namespace

TableReader::TableReader(const toml::table& table, std::string context, const std::string& path)
    : table_(&table), context_(std::move(context)), path_(&path) {}

bool TableReader::has(std::string_view key) const {
  return table_->contains(key);
}

const toml::node* TableReader::node(std::string_view key) {
  const toml::node* found = table_->get(key);
  if (found != nullptr) read_.emplace(key);
  return found;
}

int TableReader::line() const {
  return static_cast<int>(table_->source().begin.line);
}

int TableReader::line_of(std::string_view key) const {
  const toml::node* found = table_->get(key);
  return found != nullptr ? static_cast<int>(found->source().begin.line) : line();
}

std::string TableReader::location_of(std::string_view key) const {
  // A value a command-line override set names the override (its source), not a line of the file.
  if (const toml::node* found = table_->get(key); found != nullptr && found->source().path != nullptr &&
                                                  found->source().path->starts_with(kOverrideSource)) {
    return fmt::format("{} (for {})", *found->source().path, *path_);
  }
  return fmt::format("{}:{}", *path_, line_of(key));
}

void TableReader::fail_value(std::string_view key, std::string_view expected) const {
  const toml::node* found = table_->get(key);
  const std::string value = found != nullptr ? describe_value(*found) : std::string("(missing)");
  throw InputError(
      fmt::format("{}: {} key '{}' = {}: expected {}", location_of(key), context_, key, value, expected));
}

void TableReader::fail(std::string_view message) const {
  throw InputError(fmt::format("{}:{}: {}: {}", *path_, line(), context_, message));
}

void TableReader::fail_key(std::string_view key, std::string_view message) const {
  throw InputError(fmt::format("{}: {} key '{}': {}", location_of(key), context_, key, message));
}

double TableReader::number(std::string_view key, const NumberRule& rule) {
  const std::optional<double> value = optional_number(key, rule);
  if (!value) fail(fmt::format("missing key '{}': expected {}", key, rule.expected));
  return *value;
}

double TableReader::number_or(std::string_view key, double fallback, const NumberRule& rule) {
  return optional_number(key, rule).value_or(fallback);
}

std::optional<double> TableReader::optional_number(std::string_view key, const NumberRule& rule) {
  const toml::node* found = node(key);
  if (found == nullptr) return std::nullopt;
  const std::optional<double> value = as_number(*found);
  if (!value) fail_value(key, fmt::format("{} (got {})", rule.expected, type_name(*found)));
  if (!rule.accepts(*value)) fail_value(key, rule.expected);
  return value;
}

std::int64_t TableReader::integer_or(std::string_view key, std::int64_t fallback, std::int64_t min,
                                     std::int64_t max, const char* expected) {
  const toml::node* found = node(key);
  if (found == nullptr) return fallback;
  const auto* integer = found->as_integer();
  if (integer == nullptr) fail_value(key, fmt::format("{} (got {})", expected, type_name(*found)));
  const std::int64_t value = integer->get();
  if (value < min || value > max) fail_value(key, expected);
  return value;
}

std::string TableReader::string(std::string_view key, const char* expected) {
  if (!has(key)) fail(fmt::format("missing key '{}': expected {}", key, expected));
  return string_or(key, {}, expected);
}

std::string TableReader::string_or(std::string_view key, std::string fallback, const char* expected) {
  const toml::node* found = node(key);
  if (found == nullptr) return fallback;
  const auto* text = found->as_string();
  if (text == nullptr) fail_value(key, fmt::format("{} (got {})", expected, type_name(*found)));
  return text->get();
}

LostParticles read_lost_particles(TableReader& table, std::string_view key, LostParticles fallback) {
  constexpr const char* expected =
      "\"stop\" (the run stops) or \"delete\" (the particle is deleted and counted)";
  const std::string name =
      table.string_or(key, fallback == LostParticles::stop ? "stop" : "delete", expected);
  if (name == "stop") return LostParticles::stop;
  if (name == "delete") return LostParticles::delete_;
  table.fail_value(key, expected);
}

Vec3 TableReader::vec3(std::string_view key, const char* expected) {
  if (!has(key)) fail(fmt::format("missing key '{}': expected {}", key, expected));
  return vec3_or(key, Vec3::Zero(), expected);
}

Vec3 TableReader::vec3_or(std::string_view key, const Vec3& fallback, const char* expected) {
  const toml::node* found = node(key);
  if (found == nullptr) return fallback;
  const auto* array = found->as_array();
  if (array == nullptr || array->size() != 3) fail_value(key, expected);
  Vec3 result;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::optional<double> component = as_number(*array->get(i));
    if (!component || !std::isfinite(*component)) fail_value(key, expected);
    result[static_cast<Eigen::Index>(i)] = *component;
  }
  return result;
}

std::vector<Vec3> TableReader::vec3_list(std::string_view key, std::size_t count, const char* expected) {
  if (!has(key)) fail(fmt::format("missing key '{}': expected {}", key, expected));
  const auto* array = node(key)->as_array();
  if (array == nullptr || array->size() != count) fail_value(key, expected);
  std::vector<Vec3> result;
  for (const toml::node& element : *array) {
    const auto* corner = element.as_array();
    if (corner == nullptr || corner->size() != 3) fail_value(key, expected);
    Vec3 point;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::optional<double> component = as_number(*corner->get(i));
      if (!component || !std::isfinite(*component)) fail_value(key, expected);
      point[static_cast<Eigen::Index>(i)] = *component;
    }
    result.push_back(point);
  }
  return result;
}

std::vector<double> TableReader::numbers(std::string_view key, std::size_t count, const NumberRule& rule) {
  const std::string expected = count > 0
                                   ? fmt::format("an array of {} numbers, each {}", count, rule.expected)
                                   : fmt::format("an array of numbers, each {}", rule.expected);
  if (!has(key)) fail(fmt::format("missing key '{}': expected {}", key, expected));
  const toml::node* found = node(key);
  const auto* array = found->as_array();
  if (array == nullptr || (count > 0 && array->size() != count)) fail_value(key, expected);
  std::vector<double> result;
  for (const toml::node& element : *array) {
    const std::optional<double> value = as_number(element);
    if (!value || !rule.accepts(*value)) fail_value(key, expected);
    result.push_back(*value);
  }
  return result;
}

std::vector<std::string> TableReader::strings(std::string_view key, const char* expected) {
  if (!has(key)) fail(fmt::format("missing key '{}': expected {}", key, expected));
  const auto* array = node(key)->as_array();
  if (array == nullptr) fail_value(key, expected);
  std::vector<std::string> result;
  for (const toml::node& element : *array) {
    const auto* text = element.as_string();
    if (text == nullptr) fail_value(key, expected);
    result.push_back(text->get());
  }
  return result;
}

std::optional<TableReader> TableReader::table(std::string_view key) {
  const toml::node* found = node(key);
  if (found == nullptr) return std::nullopt;
  const auto* sub = found->as_table();
  if (sub == nullptr) fail_value(key, "a table");
  const std::string sub_context =
      context_ == "top level" ? fmt::format("[{}]", key)
      : context_.size() >= 2 && context_.front() == '[' && context_.back() == ']' && context_[1] != '['
          ? fmt::format("[{}.{}]", context_.substr(1, context_.size() - 2), key)
          : fmt::format("{} [{}]", context_, key);
  return TableReader(*sub, sub_context, *path_);
}

std::vector<TableReader> TableReader::array_of_tables(std::string_view key, std::string_view context_name) {
  std::vector<TableReader> result;
  const toml::node* found = node(key);
  if (found == nullptr) return result;
  const auto* array = found->as_array();
  if (array == nullptr || !array->is_array_of_tables()) {
    fail_value(key, fmt::format("an array of tables, written [[{}]]", key));
  }
  int index = 1;
  for (const toml::node& element : *array) {
    result.emplace_back(*element.as_table(), fmt::format("[[{}]] #{}", context_name, index++), *path_);
  }
  return result;
}

void TableReader::reject_unknown_keys() const {
  for (const auto& [key, value] : *table_) {
    if (read_.find(key.str()) == read_.end()) {
      throw InputError(
          fmt::format("{}: {}: unknown key '{}' = {}: not part of the scene schema "
                      "(see scenes/README.md)",
                      location_of(key.str()), context_, key.str(), describe_value(value)));
    }
  }
}

namespace {

/// Applies one `KEY=VALUE` override to `root` (SceneOverrides).
void apply_override(toml::table& root, const std::string& override_text, const std::string& path) {
  const auto bad = [&](std::string_view why) {
    throw InputError(fmt::format("--set {} (for {}): {}", override_text, path, why));
  };
  const std::size_t equals = override_text.find('=');
  if (equals == std::string::npos || equals == 0) bad("expected KEY=VALUE, KEY a TOML path such as lab.seed");
  const std::string key = override_text.substr(0, equals);
  const std::string value = override_text.substr(equals + 1);
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = key.find('.', begin);
    parts.push_back(key.substr(begin, dot - begin));
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  if (std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
    bad("a key path has no empty parts: expected names joined by dots");
  }
  // The value as TOML, its source named after the override; a bare word that is no TOML value is a string.
  const std::string source = std::string(kOverrideSource) + override_text;
  toml::table parsed;
  try {
    parsed = toml::parse("value = " + value, source);
  } catch (const toml::parse_error&) {
    std::string quoted;
    for (const char c : value) {
      if (c == '"' || c == '\\') quoted += '\\';
      quoted += c;
    }
    try {
      parsed = toml::parse("value = \"" + quoted + "\"", source);
    } catch (const toml::parse_error&) {
      bad("expected a TOML value (a number, a quoted string, true or false, an array)");
    }
  }
  toml::table* table = &root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    toml::node* next = table->get(parts[k]);
    if (next == nullptr) {
      table->insert(parts[k], toml::table{});
      next = table->get(parts[k]);
    }
    if (toml::array* array = next->as_array(); array != nullptr) {
      // An element of an array of tables by its number from 1.
      char* end = nullptr;
      const long index = std::strtol(parts[k + 1].c_str(), &end, 10);
      if (end == parts[k + 1].c_str() || *end != '\0' || index < 1 ||
          static_cast<std::size_t>(index) > array->size() ||
          !array->get(static_cast<std::size_t>(index - 1))->is_table()) {
        bad(fmt::format("'{}' is an array of {} tables: expected its element's number from 1 after it",
                        parts[k], array->size()));
      }
      table = array->get(static_cast<std::size_t>(index - 1))->as_table();
      ++k;
      if (k + 1 >= parts.size()) bad("expected a key after the element's number");
      continue;
    }
    table = next->as_table();
    if (table == nullptr)
      bad(fmt::format("'{}' is a value, not a table: a key cannot lie inside it", parts[k]));
  }
  table->insert_or_assign(parts.back(), std::move(*parsed.get("value")));
}

}  // namespace

toml::table parse_toml(std::string_view text, const std::string& path, const SceneOverrides& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(path));
  } catch (const toml::parse_error& error) {
    throw InputError(
        fmt::format("{}:{}: TOML syntax error: {}", path, error.source().begin.line, error.description()));
  }
  for (const std::string& override_text : overrides) apply_override(root, override_text, path);
  return root;
}

std::string scene_text_after(std::string_view text, const std::string& path, const SceneOverrides& overrides,
                             const toml::table& root) {
  if (overrides.empty()) return std::string(text);
  std::ostringstream out;
  out << "# " << path << " with";
  for (const std::string& o : overrides) out << " --set " << o;
  out << "\n" << root << "\n";
  return out.str();
}

std::string read_text_file(const std::string& path, std::string_view what) {
  std::error_code code;
  if (std::filesystem::is_directory(path, code)) {
    throw InputError(fmt::format("{}: cannot read {}: it is a directory", path, what));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot open {}: {}", path, what, std::strerror(errno)));
  }
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: error while reading {}", path, what));
  return content.str();
}

std::string resolve_relative(const std::string& scene_path, const std::string& relative) {
  const std::filesystem::path target(relative);
  if (target.is_absolute()) return target.string();
  return (std::filesystem::path(scene_path).parent_path() / target).lexically_normal().string();
}

}  // namespace debrislab::sim::detail
