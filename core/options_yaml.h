// One field list per options struct, read from and written to YAML by the same code.
//
// An options struct lists its fields once, in order, in
//
//     template <class Self, class Visitor>
//     static void fields(Self& o, Visitor& v) { v("lr", o.lr); v("optimizer", o.optimizer); ... }
//
// (Self is the struct or a const struct). Every reader, writer and key list below walks that list,
// so a field added there is read, written, validated for unknown keys and printed in config files
// without another line anywhere. A member whose type has a field list of its own is a nested map;
// an enum needs `to_string(E)` and `option_from_string(const std::string&, E*)` next to it (found
// by argument-dependent lookup); `std::optional<T>` reads and writes "auto" for "unset"; doubles
// print as their shortest round-trip text (core/yaml_number.h).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/yaml_number.h"

namespace lidarad {
namespace options_detail {

// accepts any field; only used to detect a field list
struct AnyField {
  template <class T>
  void operator()(const char*, T&) {}
};

template <class T, class = void>
struct HasFields : std::false_type {};
template <class T>
struct HasFields<T, std::void_t<decltype(T::fields(std::declval<T&>(), std::declval<AnyField&>()))>>
    : std::true_type {};

template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

struct KeyList {
  std::vector<std::string> keys;
  template <class T>
  void operator()(const char* key, const T&) {
    keys.emplace_back(key);
  }
};

}  // namespace options_detail

/// True for a struct with a `fields` list.
template <class T>
inline constexpr bool has_option_fields = options_detail::HasFields<T>::value;

/// The keys an options struct lists, in order.
template <class O>
std::vector<std::string> option_keys() {
  options_detail::KeyList k;
  O o;
  O::fields(o, k);
  return k.keys;
}

template <class O>
void read_options(const YAML::Node& node, const std::string& path, O* o);

/// Reads one value at `path` (for messages, e.g. "WorldModelOptions.optimizer.lr").
template <class T>
void read_option_value(const YAML::Node& node, const std::string& path, T* value) {
  if constexpr (has_option_fields<T>) {
    read_options(node, path, value);
  } else if constexpr (options_detail::IsOptional<T>::value) {
    if (node.IsNull() || (node.IsScalar() && node.Scalar() == "auto")) {
      value->reset();
      return;
    }
    typename T::value_type inner{};
    read_option_value(node, path, &inner);
    *value = inner;
  } else if constexpr (std::is_enum_v<T>) {
    if (!node.IsScalar()) throw std::invalid_argument(path + ": expected a name, got a " + (node.IsMap() ? "map" : "list"));
    try {
      option_from_string(node.Scalar(), value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(path + ": " + e.what());
    }
  } else {
    try {
      *value = node.as<T>();
    } catch (const YAML::Exception&) {
      const std::string got = node.IsScalar() ? "'" + node.Scalar() + "'" : node.IsMap() ? "a map" : "a list";
      const char* want = std::is_same_v<T, bool>           ? "true or false"
                         : std::is_floating_point_v<T>     ? "a number"
                         : std::is_integral_v<T>           ? "an integer"
                         : std::is_same_v<T, std::string>  ? "a string"
                         : options_detail::IsVector<T>::value ? "a list"
                                                           : "a value of another type";
      throw std::invalid_argument(path + ": expected " + want + ", got " + got);
    }
  }
}

namespace options_detail {
struct Reader {
  const YAML::Node& node;
  const std::string& path;
  template <class T>
  void operator()(const char* key, T& field) {
    const YAML::Node child = node[key];
    if (child) read_option_value(child, path + "." + key, &field);
  }
};
}  // namespace options_detail

/// Reads the fields of `*o` from the YAML map `node`: absent keys keep their values, a key the
/// struct does not list throws std::invalid_argument naming `path`, the key and the known keys,
/// and so does a value of the wrong type. Null leaves `*o` as it is.
template <class O>
void read_options(const YAML::Node& node, const std::string& path, O* o) {
  if (!node || node.IsNull()) return;
  if (!node.IsMap()) throw std::invalid_argument(path + ": expected a YAML map of options");
  const auto known = option_keys<O>();
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())  // a YAML complex key (`? [a, b]`): no option is named so
      throw std::invalid_argument(path + ": a key must be a plain name (line " + std::to_string(kv.first.Mark().line + 1) +
                                  " has a " + (kv.first.IsMap() ? "map" : "list") + " as a key)");
    const auto key = kv.first.Scalar();
    bool found = false;
    for (const auto& k : known) found = found || k == key;
    if (!found) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw std::invalid_argument(path + ": unknown key '" + key + "' (known keys: " + list + ")");
    }
  }
  options_detail::Reader reader{node, path};
  O::fields(*o, reader);
}

/// Options of type O from a YAML map, then `validate()`d; null gives the validated defaults.
template <class O>
O options_from_yaml(const YAML::Node& node, const std::string& what) {
  O o;
  read_options(node, what, &o);
  o.validate();
  return o;
}

/// One value as YAML.
template <class T>
YAML::Node option_value_to_yaml(const T& value);

namespace options_detail {
struct Writer {
  YAML::Node node{YAML::NodeType::Map};
  template <class T>
  void operator()(const char* key, const T& field) {
    node[key] = option_value_to_yaml(field);
  }
};
}  // namespace options_detail

/// Every field of `o` as a YAML map, in the order O lists them.
template <class O>
YAML::Node options_to_yaml(const O& o) {
  options_detail::Writer writer;
  O::fields(o, writer);
  return writer.node;
}

template <class T>
YAML::Node option_value_to_yaml(const T& value) {
  if constexpr (has_option_fields<T>) {
    return options_to_yaml(value);
  } else if constexpr (options_detail::IsOptional<T>::value) {
    return value ? option_value_to_yaml(*value) : YAML::Node("auto");
  } else if constexpr (std::is_enum_v<T>) {
    return YAML::Node(to_string(value));
  } else if constexpr (std::is_floating_point_v<T>) {
    return YAML::Node(shortest_double(static_cast<double>(value)));
  } else {
    return YAML::Node(value);
  }
}

/// `options_to_yaml` as block-style text ending in a newline.
template <class O>
std::string options_to_yaml_string(const O& o) {
  YAML::Emitter e;
  e << options_to_yaml(o);
  return std::string(e.c_str()) + "\n";
}

}  // namespace lidarad
