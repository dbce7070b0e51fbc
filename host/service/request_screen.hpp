// The checks every request passes before its body is read (the server's screen hook): a
// request refused here is answered at once, its body never read nor inflated, and its
// connection closed (the unread body cannot be taken for the next request).
#pragma once

#include "service/routes.hpp"

namespace mpuface::service {

// True (the response is set, with `Connection: close`) for:
//  - 401 a missing or wrong token (every route: health and metrics too); 403 a read token on
//    enroll or delete;
//  - 400 a Content-Length that is repeated, negative or not a number; a Transfer-Encoding other
//    than exactly "chunked"; both at once (RFC 9112 6.3: request smuggling); a body on GET,
//    HEAD or DELETE;
//  - 415 a Content-Encoding other than identity (bodies are never inflated), a multipart body;
//  - 413 a declared Content-Length over max_body_bytes.
// False otherwise: the request goes on to its route. Names the request's token (token_name).
bool screen_request(const ServiceContext& ctx, Request& req, Response& res);

}  // namespace mpuface::service
