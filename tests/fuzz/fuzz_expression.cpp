// libFuzzer target: the expression parser. Any input is either an expression or an
// ExprSyntaxError; nothing else may escape, crash or hang (scripts/fuzz.sh).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "coordkit/problems/parse.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    coordkit::problems::parse_expression(
        std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const coordkit::problems::ExprSyntaxError&) {
  }
  return 0;
}
