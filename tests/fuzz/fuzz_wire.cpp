// libFuzzer target for the messages the ranks of a sharded search exchange
// (host/identify/wire.hpp): any bytes must decode or throw mpuface::Error, never read past the
// end or allocate without bound.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "identify/wire.hpp"
#include "mpuface/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (int what = 0; what < 2; ++what) {
    try {
      mpuface::wire::Reader r(bytes);
      while (!r.done()) {
        if (what == 0) {
          mpuface::wire::get_candidate(r);
        } else {
          mpuface::wire::get_scan(r);
        }
      }
    } catch (const mpuface::Error&) {
    }
  }
  return 0;
}
