// The error every stage reports to the user: one line, no stack trace.
#pragma once
#include <stdexcept>

namespace bedload {

// A one-line user-facing error (bad input, impossible value, unwritable path).
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace bedload
