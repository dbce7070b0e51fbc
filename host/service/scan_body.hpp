// The scan in a request body: its format (Content-Type, else ?format=, else sniffed from the
// bytes), the parse, and the limits on size and points.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "mpuface/scan.hpp"
#include "service/http_message.hpp"
#include "service/service.hpp"

namespace mpuface::service {

// The parser format for a Content-Type ("ply", "obj", "off", "wrl"), "" when the type says
// nothing (application/octet-stream, text/plain, none), nullopt for any other type (415).
// Parameters (`; charset=...`) and case are ignored.
std::optional<std::string> format_of_content_type(const std::string& content_type);
// `text` without surrounding blanks, in lower case (header values and query words compare so).
std::string lower_trimmed(std::string_view text);

// Parses `body` (the request's, read by guarded_scan) into `out`, read with the query's
// intrinsics=fx,fy,cx,cy[,scale] (depth images: ?format=png), units=mm|cm|m and
// up_axis=y|z|-y|-z. On failure sends the error response (400 empty / malformed / bad ?format=
// or read option / depth image without intrinsics, 413 too many points, 415 unsupported type)
// and returns false.
bool read_scan_body(const Request& req, const std::string& body, const ServiceSettings& settings,
                    Scan& out, Response& res);

}  // namespace mpuface::service
