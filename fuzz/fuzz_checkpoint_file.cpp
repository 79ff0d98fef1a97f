/// Fuzz target: the checkpoint container (include/sph/io/checkpoint.hpp checkpoint_payload,
/// what read_checkpoint_file applies to a file's bytes) on any bytes. A file is accepted
/// (magic, version, size and checksum all right) or refused with a checkpoint_error; an
/// accepted payload must be exactly the bytes between header and checksum.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <sph/io/checkpoint.hpp>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view file(reinterpret_cast<const char*>(data), size);
  try {
    const std::string payload = sph::checkpoint_payload(file, "fuzz.sphc");
    constexpr std::size_t head = 8 + 4 + 8;
    if (payload.size() + head + 8 != size || file.substr(head, payload.size()) != payload) {
      __builtin_trap();
    }
    // Reading the payload as the strings and values a StateReader would.
    sph::StateReader r(payload);
    while (!r.at_end()) (void)r.text("fuzzed text");
  } catch (const sph::checkpoint_error&) {
  }
  return 0;
}
