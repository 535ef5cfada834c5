#include "avdet/io/published_results_reader.h"

#include "avdet/core/error.h"
#include "avdet/io/json_document.h"

namespace avdet {

using Json = nlohmann::ordered_json;

Json ParsePublishedResults(const Json& doc, const std::string& path) {
  if (!doc.is_object()) throw InputError(path, "$", "expected an object with table_teacher and table_student");
  Json out = doc;
  for (const char* table : {"table_teacher", "table_student"}) {
    if (!out.contains(table)) out[table] = Json::object();
    const Json& t = out[table];
    if (!t.is_object()) throw InputError(path, table, "expected an object {\"rows\": [...]}");
    if (!t.contains("rows")) out[table]["rows"] = Json::array();
    const Json& rows = out[table]["rows"];
    if (!rows.is_array()) throw InputError(path, std::string(table) + ".rows", "expected an array of rows");
    for (size_t i = 0; i < rows.size(); ++i) {
      const std::string at = std::string(table) + ".rows[" + std::to_string(i) + "]";
      if (!rows[i].is_object()) throw InputError(path, at, "expected an object");
      if (!rows[i].contains("approach") || !rows[i]["approach"].is_string()) {
        throw InputError(path, at + ".approach", "expected the approach's name (a string)");
      }
    }
  }
  return out;
}

Json ReadPublishedResults(const std::string& path) {
  return ParsePublishedResults(ReadJsonDocument(path, "published results"), path);
}

}  // namespace avdet
