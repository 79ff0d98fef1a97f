/// Fuzz target: the dam-break scene reader (examples/dambreak/scene.hpp, parse_scene) on any
/// text. A scene must be accepted or refused with a scene_error; any other exception, a crash,
/// a leak or undefined behaviour is a finding. The text is read as if it were a file in
/// examples/dambreak/, so that [measured] file = "data/..." finds the real measured series.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const dambreak::Scene s = dambreak::parse_scene(text, SPH_DAMBREAK_DIR "/fuzz.toml");
    // What the program does next with an accepted scene, short of building particles.
    volatile double c0 = s.sound_speed();
    volatile bool symmetric = s.symmetric_about_mid_width();
    volatile std::size_t canonical = s.canonical().size();
    (void)c0;
    (void)symmetric;
    (void)canonical;
  } catch (const dambreak::scene_error&) {
  }
  return 0;
}
