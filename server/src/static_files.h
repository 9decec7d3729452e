#pragma once
// The dashboard's own files, and only those: an allow-list made from the static directory
// when the server starts. Dotfiles, node_modules/, package*.json and anything that is not a
// regular file are left out, except the scripts index.html's import map names under
// node_modules/ (the dashboard's three.js); request paths with NUL, backslashes, ".." or bad
// escapes are refused before any lookup.

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace gs::server {

class StaticFiles {
 public:
  struct Entry {
    std::filesystem::path path;
    std::string content_type;
  };

  // Lists `dir`'s servable files; false (with `why`) if it is not a readable directory.
  bool load(const std::filesystem::path& dir, std::string* why);

  // The file for a request path ("/" and ".../" mean index.html). Nothing when there is none;
  // then `why` is empty for "not there" (404) and says what is wrong with a malformed path (400).
  std::optional<Entry> lookup(const std::string& url_path, std::string* why) const;

  size_t size() const { return files_.size(); }

 private:
  void addImportMapScripts(const std::filesystem::path& dir);

  std::map<std::string, Entry> files_;  // keyed by URL path, "/index.html", "/js/main.js"
};

}  // namespace gs::server
