// Loading option structs from JSON: fields that are absent keep their defaults, unknown
// fields and wrong types are errors (so a typo in a config does not pass silently).
//
// A struct opts in with NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT next to its
// definition (see perception_json.h, manipulation_json.h).
#ifndef YOUBOT_SERVER_AUTONOMY_PERCEPTION_OPTIONS_JSON_H_
#define YOUBOT_SERVER_AUTONOMY_PERCEPTION_OPTIONS_JSON_H_

#include <string>

#include <nlohmann/json.hpp>

namespace youbot::autonomy {

namespace options_json_detail {
// Names the first key of `given` that `reference` (a defaults document) does not have.
inline bool FindUnknownKey(const nlohmann::json& given, const nlohmann::json& reference,
                           const std::string& path, std::string* error) {
  if (!given.is_object() || !reference.is_object()) return false;
  for (auto it = given.begin(); it != given.end(); ++it) {
    const std::string key_path = path.empty() ? it.key() : path + "." + it.key();
    const auto ref = reference.find(it.key());
    if (ref == reference.end()) {
      *error = key_path + ": unknown option";
      return true;
    }
    if (FindUnknownKey(it.value(), *ref, key_path, error)) return true;
  }
  return false;
}
}  // namespace options_json_detail

// Reads options of type T from `j` on top of T's defaults. Returns false and sets *error
// (naming the field) when `j` is not an object, has an unknown key or a wrong type.
template <typename T>
bool LoadOptions(const nlohmann::json& j, T* out, std::string* error) {
  std::string local;
  std::string* err = error ? error : &local;
  if (!j.is_object()) {
    *err = "options: expected a JSON object";
    return false;
  }
  const nlohmann::json reference = T{};
  if (options_json_detail::FindUnknownKey(j, reference, "", err)) return false;
  try {
    *out = j.get<T>();
  } catch (const nlohmann::json::exception& e) {
    *err = std::string("options: ") + e.what();
    return false;
  }
  return true;
}

// The options as JSON, e.g. to log the configuration in use.
template <typename T>
nlohmann::json OptionsToJson(const T& options) {
  return options;
}

}  // namespace youbot::autonomy

#endif  // YOUBOT_SERVER_AUTONOMY_PERCEPTION_OPTIONS_JSON_H_
