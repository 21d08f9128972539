// static_files: maps a request target to a file below the web root (or the proto folder
// for /proto/...), safely: percent-decoding, no "..", no dot-files, no backslashes or NULs.
#ifndef YOUBOT_SERVER_DASHBOARD_STATIC_FILES_H_
#define YOUBOT_SERVER_DASHBOARD_STATIC_FILES_H_

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace youbot::server::dashboard {

// Decodes %XX escapes; nullopt for a malformed escape or an encoded NUL.
std::optional<std::string> PercentDecode(std::string_view in);

// The file for `target` ("/js/main.js?x=1"): "/" is index.html; "/proto/..." lies in
// proto_root; everything else (node_modules included) in web_root. nullopt when the
// target is unsafe or malformed. The file may not exist.
std::optional<std::filesystem::path> ResolveTarget(std::string_view target,
                                                   const std::filesystem::path& web_root,
                                                   const std::filesystem::path& proto_root);

// Content-Type for a file name by its extension.
std::string_view MimeType(std::string_view path);

}  // namespace youbot::server::dashboard

#endif  // YOUBOT_SERVER_DASHBOARD_STATIC_FILES_H_
