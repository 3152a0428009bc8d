#pragma once
// Error handling: Expected<T> for anything that can fail at run time (tl::expected).
#include <stdexcept>
#include <string>
#include <tl/expected.hpp>

namespace mimic {

struct Error {
  std::string message;
};

template <class T>
using Expected = tl::expected<T, Error>;

inline tl::unexpected<Error> fail(std::string message) {
  return tl::unexpected<Error>(Error{std::move(message)});
}

// Thrown only during start-up (configure/activate); mimic::run turns it into an exit code.
struct StartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace mimic
