#include "haze/input/value.hpp"

namespace haze::input {

bool Value::is_string() const { return m_toml ? m_toml->is_string() : m_json->is_string(); }
bool Value::is_integer() const {
  if (m_toml) return m_toml->is_integer();
  return m_json->is_number_integer() &&
         (!m_json->is_number_unsigned() || m_json->get<unsigned long long>() <= 0x7fffffffffffffffULL);
}
bool Value::is_table() const { return m_toml ? m_toml->is_table() : m_json->is_object(); }
bool Value::is_array() const { return m_toml ? m_toml->is_array() : m_json->is_array(); }

std::string Value::string() const { return m_toml ? m_toml->as_string()->get() : m_json->get<std::string>(); }

std::optional<double> Value::number() const {
  if (m_toml) {
    if (auto i = m_toml->as_integer()) return static_cast<double>(i->get());
    if (auto f = m_toml->as_floating_point()) return f->get();
    return std::nullopt;
  }
  if (m_json->is_number()) return m_json->get<double>();
  return std::nullopt;
}

long long Value::integer() const { return m_toml ? m_toml->as_integer()->get() : m_json->get<long long>(); }

std::size_t Value::size() const { return m_toml ? m_toml->as_array()->size() : m_json->size(); }

Value Value::at(std::size_t i) const { return m_toml ? Value(*m_toml->as_array()->get(i)) : Value((*m_json)[i]); }

std::optional<Value> Value::get(std::string_view key) const {
  if (m_toml) {
    if (const toml::node* n = m_toml->as_table()->get(key)) return Value(*n);
    return std::nullopt;
  }
  const auto it = m_json->find(key);
  if (it == m_json->end()) return std::nullopt;
  return Value(*it);
}

std::vector<std::pair<std::string, SourcePosition>> Value::keys() const {
  std::vector<std::pair<std::string, SourcePosition>> out;
  if (m_toml) {
    for (auto&& [k, v] : *m_toml->as_table())
      out.emplace_back(std::string(k.str()), SourcePosition{k.source().begin.line, k.source().begin.column});
  } else {
    for (auto it = m_json->begin(); it != m_json->end(); ++it) out.emplace_back(it.key(), SourcePosition{});
  }
  return out;
}

SourcePosition Value::position() const {
  if (m_toml) return {m_toml->source().begin.line, m_toml->source().begin.column};
  return {};
}

std::string Value::describe() const {
  if (m_json) {
    const nlohmann::json& j = *m_json;
    if (j.is_string()) return "a string";
    if (j.is_number_integer()) return "an integer";
    if (j.is_number()) return "a number";
    if (j.is_boolean()) return "a boolean";
    if (j.is_object()) return "an object";
    if (j.is_array()) return "an array of " + std::to_string(j.size()) + (j.size() == 1 ? " value" : " values");
    return "null";
  }
  const toml::node& n = *m_toml;
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: {
      const std::size_t k = n.as_array()->size();
      return "an array of " + std::to_string(k) + (k == 1 ? " value" : " values");
    }
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time: return "a date or time";
    default: return "nothing";
  }
}

}  // namespace haze::input
