#pragma once
// multipart/form-data (RFC 7578) for the REST frame upload: the boundary from the
// Content-Type, and the parts of a body that is already bounded in size.

#include <optional>
#include <string>
#include <vector>

namespace gs::server {

struct MultipartPart {
  std::string name;          // Content-Disposition name=
  std::string filename;      // Content-Disposition filename=, may be empty
  std::string content_type;  // the part's Content-Type, "text/plain" when absent
  std::string content;
};

// The boundary of a "multipart/form-data; boundary=..." content type, or nothing.
std::optional<std::string> multipartBoundary(const std::string& content_type);

// Splits `body` into its parts; on a malformed body, what is wrong with it.
std::optional<std::string> parseMultipart(const std::string& body, const std::string& boundary,
                                          std::vector<MultipartPart>* parts);

}  // namespace gs::server
