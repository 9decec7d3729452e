#include "static_files.h"

#include <fstream>
#include <regex>

namespace gs::server {
namespace {

namespace fs = std::filesystem;

bool excluded(const std::string& name, bool is_dir) {
  if (name.empty() || name[0] == '.') return true;
  if (is_dir) return name == "node_modules";
  return name.rfind("package", 0) == 0 && name.size() >= 5 &&
         name.compare(name.size() - 5, 5, ".json") == 0;
}

std::string contentType(const fs::path& p) {
  static const std::map<std::string, std::string> types = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".txt", "text/plain; charset=utf-8"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".jpg", "image/jpeg"},
      {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},
      {".woff2", "font/woff2"},
  };
  const auto it = types.find(p.extension().string());
  return it == types.end() ? "application/octet-stream" : it->second;
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool isScript(const fs::path& p) { return p.extension() == ".js" || p.extension() == ".mjs"; }

}  // namespace

// From node_modules only the scripts index.html's import map names: a file entry brings the
// scripts beside it (a module's own imports, e.g. three.module.js -> three.core.js), a
// directory entry ("pkg/dir/") the scripts below it. No package metadata, no dev tools.
void StaticFiles::addImportMapScripts(const fs::path& dir) {
  std::ifstream in(dir / "index.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::regex entry(R"re("\./(node_modules/[A-Za-z0-9@._/-]+)")re");
  std::error_code ec;
  auto add = [&](const fs::path& file) {
    const auto status = fs::symlink_status(file, ec);
    if (ec || !fs::is_regular_file(status) || !isScript(file)) return;
    const std::string name = file.filename().string();
    if (excluded(name, false)) return;
    files_["/" + fs::relative(file, dir, ec).generic_string()] = Entry{file, contentType(file)};
  };
  for (std::sregex_iterator it(html.begin(), html.end(), entry), end; it != end; ++it) {
    const std::string rel = (*it)[1];
    if (rel.find("..") != std::string::npos || rel.find("/.") != std::string::npos) continue;
    const fs::path target = dir / rel;
    if (rel.back() == '/') {
      if (!fs::is_directory(target, ec)) continue;
      fs::recursive_directory_iterator walk(target, fs::directory_options::none, ec), stop;
      for (; !ec && walk != stop; walk.increment(ec)) {
        const auto st = walk->symlink_status(ec);
        const std::string n = walk->path().filename().string();
        if (fs::is_directory(st)) {
          if (excluded(n, true)) walk.disable_recursion_pending();
          continue;
        }
        add(walk->path());
      }
    } else {
      for (const auto& e : fs::directory_iterator(target.parent_path(), ec)) add(e.path());
    }
  }
}

bool StaticFiles::load(const fs::path& dir, std::string* why) {
  files_.clear();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    if (why) *why = "not a directory";
    return false;
  }
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end;
  if (ec) {
    if (why) *why = ec.message();
    return false;
  }
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const auto status = it->symlink_status(ec);
    const std::string name = it->path().filename().string();
    if (fs::is_directory(status)) {
      if (excluded(name, true)) it.disable_recursion_pending();
      continue;
    }
    if (!fs::is_regular_file(status) || excluded(name, false)) continue;
    const std::string url = "/" + fs::relative(it->path(), dir, ec).generic_string();
    if (ec) continue;
    files_[url] = Entry{it->path(), contentType(it->path())};
  }
  addImportMapScripts(dir);
  return true;
}

std::optional<StaticFiles::Entry> StaticFiles::lookup(const std::string& url_path,
                                                      std::string* why) const {
  why->clear();
  std::string path;
  for (size_t i = 0; i < url_path.size(); ++i) {
    char c = url_path[i];
    if (c == '%') {
      const int hi = i + 2 < url_path.size() ? hexValue(url_path[i + 1]) : -1;
      const int lo = hi >= 0 ? hexValue(url_path[i + 2]) : -1;
      if (lo < 0) {
        *why = "malformed percent-escape in path";
        return std::nullopt;
      }
      c = static_cast<char>(hi * 16 + lo);
      i += 2;
    }
    if (c == '\0') {
      *why = "NUL in path";
      return std::nullopt;
    }
    if (c == '\\') {
      *why = "backslash in path";
      return std::nullopt;
    }
    path += c;
  }
  if (path.empty() || path[0] != '/') {
    *why = "path must start with /";
    return std::nullopt;
  }
  for (size_t start = 1; start <= path.size();) {
    const auto slash = path.find('/', start);
    const auto seg =
        path.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (seg == "..") {
      *why = "'..' in path";
      return std::nullopt;
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (path.back() == '/') path += "index.html";
  const auto it = files_.find(path);
  if (it == files_.end()) return std::nullopt;
  return it->second;
}

}  // namespace gs::server
