// Generates schemas/<type>.schema.json from the field tables, so the two cannot drift apart.
#include "ohby/io/schema.hpp"

#include <nlohmann/json.hpp>

namespace ohby::io {

std::string json_schema(const rec::TableInfo& table) {
    using json = nlohmann::ordered_json;
    json s;
    s["$schema"] = "https://json-schema.org/draft/2020-12/schema";
    s["$id"] = "https://ohby.invalid/schemas/" + std::string(table.type) + ".schema.json";
    s["title"] = std::string(table.type);
    s["description"] = std::string(table.doc) + " (ohby/" + std::string(table.type) + "/" +
                       std::to_string(table.major) + ")";
    s["type"] = "object";
    json props;
    props["type"] = json{{"const", std::string(table.type)}};
    json required = json::array({"type"});
    for (const rec::FieldInfo* f : table.fields) {
        json p;
        std::string doc(f->doc);
        if (!f->unit.empty()) doc += " [" + std::string(f->unit) + "]";
        p["description"] = doc;
        switch (f->kind) {
            case rec::Kind::real: p["type"] = "number"; break;
            case rec::Kind::integer: p["type"] = "integer"; break;
            case rec::Kind::boolean: p["type"] = "boolean"; break;
            case rec::Kind::text: p["type"] = "string"; break;
            case rec::Kind::points: {
                p["type"] = "array";
                json pair{{"type", "array"},
                          {"prefixItems", json::array({json{{"type", "number"}, {"minimum", -90}, {"maximum", 90}},
                                                       json{{"type", "number"}, {"minimum", -360}, {"maximum", 360}}})},
                          {"minItems", 2},
                          {"maxItems", 2}};
                p["items"] = pair;
                p["minItems"] = 1;
                break;
            }
        }
        if (!f->choices.empty()) {
            json e = json::array();
            for (auto c : f->choices) e.push_back(std::string(c));
            p["enum"] = e;
        }
        if (f->min_wire) {
            p[f->exclusive_min ? "exclusiveMinimum" : "minimum"] = *f->min_wire;
        }
        if (f->max_wire) p["maximum"] = *f->max_wire;
        props[std::string(f->name)] = p;
        if (f->required) required.push_back(std::string(f->name));
    }
    s["properties"] = props;
    s["required"] = required;
    // Unknown fields are ignored by readers (STYLE.md 2), so schemas allow them.
    s["additionalProperties"] = true;
    return s.dump(2) + "\n";
}

}  // namespace ohby::io
