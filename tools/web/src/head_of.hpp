#pragma once
// The decisive fields of a head that Boost.Beast's parser has read (the server's and
// ParseRequestHead's one conversion). Not realtime-safe.
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>

#include "rotorlab/web/routing.hpp"

namespace rotorlab::web {

RequestHead HeadOf(const boost::beast::http::request_parser<boost::beast::http::empty_body>& parser);

}  // namespace rotorlab::web
