// libFuzzer target: a problem file loaded and compiled. Any input is a game or an InputError
// (file, line, column and a reason); nothing else may escape, crash or hang (scripts/fuzz.sh).
// Horizons are capped so that a valid but huge problem is not mistaken for a hang.
#include <cstddef>
#include <cstdint>
#include <string>

#include "coordkit/problems/compiled_game.hpp"
#include "coordkit/problems/loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const coordkit::problems::Game game =
        coordkit::problems::load_game_from_string(text, "fuzz.yaml");
    if (game.horizon > 50 || game.agents.size() > 20) return 0;
    coordkit::problems::compile(game);
  } catch (const coordkit::problems::InputError&) {
  }
  return 0;
}
