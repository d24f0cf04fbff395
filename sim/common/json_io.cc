#include "sim/common/json_io.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "sim/common/errors.h"

namespace ortamp {

nlohmann::json readJsonFile(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw UserError(path + ": is a folder, not a JSON file");
  std::ifstream in(path);
  if (!in) throw UserError(path + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    // A syntax error, or a number too large for a double (1e999). nlohmann's message carries
    // the byte position; keep it on one line.
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    throw UserError(path + ": malformed JSON (" + msg + ")");
  }
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw UserError(path + ": cannot write (is the folder there and writable?)");
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw UserError(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw UserError(path + ": cannot rename temporary file into place");
  }
}

void makeDirectories(const std::string& dir) {
  std::string path;
  std::stringstream in(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') path = "/";
  while (std::getline(in, part, '/')) {
    if (part.empty()) continue;
    path += part + "/";
    if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST)
      throw UserError(dir + ": cannot create folder");
  }
}

double requireNumber(const nlohmann::json& j, const std::string& key, const std::string& context) {
  if (!j.is_object() || !j.contains(key)) throw UserError(context + ": missing key '" + key + "'");
  const auto& v = j.at(key);
  if (!v.is_number()) throw UserError(context + ": key '" + key + "' must be a number");
  return v.get<double>();
}

int requireInt(const nlohmann::json& j, const std::string& key, const std::string& context) {
  if (!j.is_object() || !j.contains(key)) throw UserError(context + ": missing key '" + key + "'");
  const auto& v = j.at(key);
  if (!v.is_number_integer()) throw UserError(context + ": key '" + key + "' must be an integer");
  return v.get<int>();
}

}  // namespace ortamp
