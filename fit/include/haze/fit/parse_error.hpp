#pragma once
// The error every profile reader throws for a malformed input file: input::ParseError (see
// haze/input/parse_error.hpp), shared with the distribution-file reader.
#include "haze/input/parse_error.hpp"

namespace haze::fit {

using input::ParseError;
using input::quote_for_message;

}  // namespace haze::fit
