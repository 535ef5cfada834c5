// Small JSON files read whole with nlohmann-json (splits, manifests,
// published results, exported detections), with the same error positions
// as the streamed readers of json_input.h: a line and column for malformed
// JSON, a JSON path for a value of the wrong kind.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace avdet {

// Throws InputError naming `path` when `text` starts with a UTF-8
// byte-order mark or holds a NUL byte, which JSON text cannot hold (both
// would otherwise be reported as a misleading syntax error).
void CheckJsonText(const std::string& path, std::string_view text);

// The line and column ("line 3, column 14") and nature of the first syntax
// error in `text`; nullopt when the text is valid JSON.
std::optional<std::pair<std::string, std::string>> LocateJsonSyntaxError(std::string_view text);

// Reads and parses `path` (`what` names its content, for messages); throws
// InputError naming the file for a missing file, a directory, malformed
// JSON or an object that holds one key twice. `callback` is nlohmann's parser callback (it may throw InputError).
nlohmann::ordered_json ReadJsonDocument(const std::string& path, const std::string& what,
                                        const nlohmann::ordered_json::parser_callback_t& callback = nullptr);

// The string member `name` of `object`, or `fallback` when absent; throws
// InputError at `where`.`name` when present but not a string.
std::string StringMember(const nlohmann::ordered_json& object, const std::string& name,
                         const std::string& file, const std::string& where,
                         const std::string& fallback = "");

}  // namespace avdet
