#include "service/scan_body.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>
#include <utility>

#include "mpuface/error.hpp"
#include "mpuface/scan_io.hpp"
#include "service/http_errors.hpp"

namespace mpuface::service {

namespace {

// Media types of scans as seen in the wild (registered or not) and the parser each one selects.
constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kMediaTypes = {{
    {"application/ply", "ply"},
    {"application/x-ply", "ply"},
    {"model/ply", "ply"},
    {"model/x-ply", "ply"},
    {"model/obj", "obj"},
    {"application/x-obj", "obj"},
    {"text/x-obj", "obj"},
    {"model/off", "off"},
    {"application/x-off", "off"},
    {"model/vrml", "wrl"},
    {"x-world/x-vrml", "wrl"},
    {"model/x3d-vrml", "wrl"},
    {"application/octet-stream", ""},
    {"text/plain", ""},
}};

// What ?format= may name: every reader parse_scan_bytes has.
constexpr std::array<std::string_view, 9> kFormatNames = {"ply", "obj", "off", "wrl", "vrml",
                                                          "abs", "xyz", "pcd", "png"};

// The scan-reading options of the query (intrinsics=, units=, up_axis=: the command line's
// --intrinsics, --units, --up-axis). Sends 400 and returns false for a bad value.
bool query_read_options(const Request& req, ScanReadOptions& out, Response& res) {
  try {
    if (req.has_param("intrinsics")) {
      out.intrinsics = parse_intrinsics(req.get_param_value("intrinsics"));
    }
    if (req.has_param("units")) out.units = parse_length_unit(req.get_param_value("units"));
    if (req.has_param("up_axis")) out.up_axis = parse_up_axis(req.get_param_value("up_axis"));
  } catch (const Error& e) {
    send_error(res, 400, "bad_request", std::string("query parameter ") + e.what());
    return false;
  }
  return true;
}

}  // namespace

std::string lower_trimmed(std::string_view text) {
  const std::size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return "";
  const std::size_t end = text.find_last_not_of(" \t");
  std::string out(text.substr(begin, end - begin + 1));
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::optional<std::string> format_of_content_type(const std::string& content_type) {
  const std::string type =
      lower_trimmed(std::string_view(content_type)
                        .substr(0, std::min(content_type.find(';'), content_type.size())));
  if (type.empty()) return std::string();
  for (const auto& [media, format] : kMediaTypes) {
    if (type == media) return std::string(format);
  }
  return std::nullopt;
}

bool read_scan_body(const Request& req, const std::string& body, const ServiceSettings& settings,
                    Scan& out, Response& res) {
  const std::string content_type = req.get_header_value("Content-Type");
  const std::optional<std::string> by_type = format_of_content_type(content_type);
  if (!by_type) {
    // curl sends a form type with --data-binary unless told otherwise: say how to fix it.
    const bool form = content_type.starts_with("application/x-www-form-urlencoded");
    send_error(res, 415, "unsupported_media_type",
               "Content-Type '" + content_type +
                   "' is not a scan type: send application/ply, model/obj, model/off, "
                   "model/vrml, or application/octet-stream to have the format sniffed" +
                   (form ? " (with curl: -H 'Content-Type: application/ply')" : ""));
    return false;
  }
  std::string format = *by_type;
  if (format.empty() && req.has_param("format")) {
    format = lower_trimmed(req.get_param_value("format"));
    if (std::find(kFormatNames.begin(), kFormatNames.end(), format) == kFormatNames.end()) {
      send_error(res, 400, "bad_request",
                 "?format=" + req.get_param_value("format") +
                     " is not a scan format: ply, obj, off, wrl, abs, xyz, pcd or png");
      return false;
    }
  }
  ScanReadOptions options;
  if (!query_read_options(req, options, res)) return false;
  if (body.empty()) {
    send_error(res, 400, "bad_request", "empty body: send a scan (PLY, OBJ, OFF or VRML)");
    return false;
  }
  // The declared size first: a header that claims more points than allowed is refused before
  // anything is decoded or allocated.
  const ScanFormat declared_format = format.empty()    ? ScanFormat::kUnknown
                                     : format == "ply" ? ScanFormat::kPly
                                     : format == "pcd" ? ScanFormat::kPcd
                                     : format == "png" ? ScanFormat::kPng
                                                       : ScanFormat::kObj;  // no declared count
  if (const auto declared = declared_points(body, declared_format);
      declared && *declared > settings.max_points) {
    send_error(res, 413, "too_large",
               "scan declaring " + std::to_string(*declared) + " points is over the limit of " +
                   std::to_string(settings.max_points) + " points (--max-points)");
    return false;
  }
  const Status parsed = parse_scan_bytes(body, format, "request body", options, out);
  if (!parsed.ok()) {
    send_status(res, parsed);
    return false;
  }
  if (out.points.size() > settings.max_points) {
    send_error(res, 413, "too_large",
               "scan of " + std::to_string(out.points.size()) + " points is over the limit of " +
                   std::to_string(settings.max_points) + " points (--max-points)");
    return false;
  }
  return true;
}

}  // namespace mpuface::service
