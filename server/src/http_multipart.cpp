#include "http_multipart.h"

#include <cctype>

namespace gs::server {
namespace {

constexpr size_t kMaxParts = 16;

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The value of `key` among "; key=value" parameters (quoted or not), or nothing.
std::optional<std::string> param(const std::string& header, const std::string& key) {
  size_t pos = header.find(';');
  while (pos != std::string::npos) {
    ++pos;
    const auto eq = header.find('=', pos);
    if (eq == std::string::npos) return std::nullopt;
    const std::string k = lower(trim(header.substr(pos, eq - pos)));
    size_t v = eq + 1;
    std::string value;
    size_t next;
    if (v < header.size() && header[v] == '"') {
      const auto close = header.find('"', v + 1);
      if (close == std::string::npos) return std::nullopt;
      value = header.substr(v + 1, close - v - 1);
      next = header.find(';', close);
    } else {
      next = header.find(';', v);
      value = trim(header.substr(v, next == std::string::npos ? std::string::npos : next - v));
    }
    if (k == key) return value;
    pos = next;
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> multipartBoundary(const std::string& content_type) {
  const std::string type = lower(trim(content_type.substr(0, content_type.find(';'))));
  if (type != "multipart/form-data") return std::nullopt;
  auto b = param(content_type, "boundary");
  if (!b || b->empty() || b->size() > 70) return std::nullopt;
  return b;
}

std::optional<std::string> parseMultipart(const std::string& body, const std::string& boundary,
                                          std::vector<MultipartPart>* parts) {
  parts->clear();
  const std::string delim = "--" + boundary;
  size_t pos = body.find(delim);
  if (pos == std::string::npos) return "no multipart boundary in the body";
  pos += delim.size();
  for (;;) {
    if (body.compare(pos, 2, "--") == 0) return std::nullopt;  // the closing delimiter
    if (body.compare(pos, 2, "\r\n") != 0) return "malformed multipart delimiter";
    pos += 2;
    const auto head_end = body.find("\r\n\r\n", pos);
    if (head_end == std::string::npos)
      return "multipart part without a blank line after its headers";
    MultipartPart part;
    part.content_type = "text/plain";
    bool disposition = false;
    size_t line = pos;
    while (line < head_end) {
      auto eol = body.find("\r\n", line);
      if (eol == std::string::npos || eol > head_end) eol = head_end;
      const std::string h = body.substr(line, eol - line);
      const auto colon = h.find(':');
      if (colon == std::string::npos) return "malformed multipart header";
      const std::string name = lower(trim(h.substr(0, colon)));
      const std::string value = trim(h.substr(colon + 1));
      if (name == "content-disposition") {
        if (lower(trim(value.substr(0, value.find(';')))) != "form-data") {
          return "multipart part is not form-data";
        }
        auto n = param(value, "name");
        if (!n) return "multipart part without a name";
        part.name = *n;
        part.filename = param(value, "filename").value_or("");
        disposition = true;
      } else if (name == "content-type") {
        part.content_type = value;
      }
      line = eol + 2;
    }
    if (!disposition) return "multipart part without Content-Disposition";
    const size_t content = head_end + 4;
    const auto end = body.find("\r\n" + delim, content);
    if (end == std::string::npos) return "multipart part not terminated by the boundary";
    part.content = body.substr(content, end - content);
    if (parts->size() >= kMaxParts) return "too many multipart parts";
    parts->push_back(std::move(part));
    pos = end + 2 + delim.size();
  }
}

}  // namespace gs::server
