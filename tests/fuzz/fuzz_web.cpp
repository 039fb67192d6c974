// Fuzz the request path of `rotorlab web`: a request head through Boost.Beast's parser under the
// server's 16 KiB limit (ParseRequestHead), then the route it gets (RouteRequest); and the same
// bytes as a Foxglove client's text and binary messages. Nothing may crash or throw but the
// documented std::invalid_argument, a refused head has its status, and a file route never leaves
// the document root.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "rotorlab/web/foxglove.hpp"
#include "rotorlab/web/routing.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  int status = -1;
  std::string why;
  const auto head = rotorlab::web::ParseRequestHead(bytes, 16 * 1024, &status, &why);
  if (!head) {
    if (status != 0 && status != 400 && status != 431) std::abort();
  } else {
    const auto route = rotorlab::web::RouteRequest(*head, {rotorlab::web::foxglove::kSubprotocol});
    if (route.kind == rotorlab::web::Route::Kind::kFile) {
      // Under the root: relative, no segment "." or ".." ("a..b" is a name), no backslash or escape.
      const std::string& f = route.file;
      if (f.empty() || f.front() == '/' || f.find('\\') != std::string::npos || f.find('%') != std::string::npos) std::abort();
      size_t start = 0;
      while (start <= f.size()) {
        size_t slash = f.find('/', start);
        if (slash == std::string::npos) slash = f.size();
        const std::string_view part(f.data() + start, slash - start);
        if (part == ".." || part == ".") std::abort();
        start = slash + 1;
      }
    }
    if (route.kind == rotorlab::web::Route::Kind::kRefused && (route.status < 400 || route.status > 499)) std::abort();
  }
  try {
    (void)rotorlab::web::foxglove::ParseText(bytes);
  } catch (const std::invalid_argument&) {
  }
  try {
    (void)rotorlab::web::foxglove::ParseBinary(bytes);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
