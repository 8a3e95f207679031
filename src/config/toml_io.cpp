// The configuration in and out of TOML, through toml++ (Debian's libtomlplusplus-dev,
// header-only here: the board needs no runtime library for it).
#include <toml++/toml.h>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/schema.hpp"
#include "core/error.hpp"

namespace sh::config {
namespace {

constexpr std::size_t kMaxFileBytes = 64 * 1024;

std::string where(const toml::source_region& at) {
  return (at.path ? *at.path : std::string("?")) + ":" + std::to_string(at.begin.line) + ":" +
         std::to_string(at.begin.column);
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date or time";
  }
}

[[noreturn]] void wrong_type(std::string_view key, const char* expected, const toml::node& node) {
  fail(where(node.source()), key, std::string("expected ") + expected + ", got " + type_name(node));
}

std::int64_t value_of(const IntKey& key, const toml::node& node) {
  if (const auto* v = node.as_integer()) return v->get();
  wrong_type(key.name, "an integer", node);
}

double value_of(const NumberKey& key, const toml::node& node) {
  if (const auto* v = node.as_floating_point()) return v->get();
  if (const auto* v = node.as_integer()) return static_cast<double>(v->get());
  wrong_type(key.name, "a number", node);
}

std::string text_of(std::string_view key, const toml::node& node) {
  if (const auto* v = node.as_string()) return v->get();
  wrong_type(key, "a string", node);
}
std::string value_of(const ChoiceKey& key, const toml::node& node) {
  return text_of(key.name, node);
}
std::string value_of(const TextKey& key, const toml::node& node) {
  return text_of(key.name, node);
}

bool value_of(const FlagKey& key, const toml::node& node) {
  if (const auto* v = node.as_boolean()) return v->get();
  wrong_type(key.name, "true or false", node);
}

std::vector<std::string> value_of(const ListKey& key, const toml::node& node) {
  const toml::array* items = node.as_array();
  if (!items) wrong_type(key.name, "an array of strings", node);
  std::vector<std::string> list;
  for (const toml::node& item : *items)
    list.push_back(text_of(std::string(key.name) + "[" + std::to_string(list.size()) + "]", item));
  return list;
}

void read_key(const std::string& key, const toml::key& name, const toml::node& node, Configured& into) {
  bool known = false;
  visit_keys(into.config, [&](const auto& spec, auto& field) {
    if (spec.name != key) return;
    known = true;
    const std::string at = where(node.source());
    field = value_of(spec, node);
    check(spec, field, at);
    into.origins[key] = at;
  });
  if (!known) fail(where(name.source()), key, "unknown key" + nearest_known(key, false));
}

void read_section(const toml::key& section, const toml::node& node, Configured& into) {
  const std::string name(section.str());
  const toml::table* table = node.as_table();
  if (!is_section(name))
    fail(where(section.source()), name, (table ? "unknown section" : "unknown key") + nearest_known(name, table));
  if (!table) fail(where(node.source()), name, "expected a table ([" + name + "]), got " + type_name(node));
  for (auto&& [key, value] : *table) read_key(name + "." + std::string(key.str()), key, value, into);
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": a folder, not a configuration file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read the configuration file: " + std::strerror(errno));
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes) throw Error(path + ": over 64 KiB, not a configuration file");
  return text;
}

std::string toml_text(std::int64_t v) {
  return std::to_string(v);
}
std::string toml_text(double v) {
  return number_text(v);
}
std::string toml_text(bool v) {
  return v ? "true" : "false";
}
std::string toml_text(const std::string& v) {
  std::ostringstream out;
  out << toml::value<std::string>(v);
  return out.str();
}
std::string toml_text(const std::vector<std::string>& list) {
  std::string out;
  for (const std::string& item : list) out += (out.empty() ? "" : ", ") + toml_text(item);
  return "[" + out + "]";
}

}  // namespace

void apply_toml(std::string_view text, const std::string& source, Configured& into) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    throw Error(where(e.source()) + ": TOML syntax error: " + std::string(e.description()));
  }
  for (auto&& [section, node] : root) read_section(section, node, into);
}

void apply_file(const std::string& path, Configured& into) {
  apply_toml(read_file(path), path, into);
}

Configured compiled_defaults() {
  Configured c;
  apply_toml(board_defaults_toml(), "compiled-in defaults (board " + std::string(board_name()) + ")", c);
  return c;
}

std::string to_toml(const Config& c) {
  std::string out;
  std::string section;
  visit_keys(c, [&](const auto& key, const auto& value) {
    const std::size_t dot = key.name.find('.');
    if (key.name.substr(0, dot) != section) {
      section = key.name.substr(0, dot);
      out += (out.empty() ? "[" : "\n[") + section + "]\n";
    }
    out += std::string(key.name.substr(dot + 1)) + " = " + toml_text(value) + "\n";
  });
  return out;
}

}  // namespace sh::config
