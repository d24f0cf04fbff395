// Small helpers for reading and writing JSON files with errors that name the file and the key.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace ortamp {

// Parses a JSON file; throws UserError "<path>: <reason>" if it is missing or malformed.
nlohmann::json readJsonFile(const std::string& path);

// Writes text to path atomically: a temporary file beside it, then rename.
void writeFileAtomically(const std::string& path, const std::string& text);

// Creates a folder and its parents (like mkdir -p); throws UserError if it cannot.
void makeDirectories(const std::string& dir);

// Typed access to a required key; throws UserError "<context>: <key> ..." when it is missing or
// of the wrong type.
double requireNumber(const nlohmann::json& j, const std::string& key, const std::string& context);
int requireInt(const nlohmann::json& j, const std::string& key, const std::string& context);

}  // namespace ortamp
