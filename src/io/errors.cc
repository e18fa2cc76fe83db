#include "knuckle/io/errors.h"

namespace knuckle {

InputError::InputError(const std::string& file, const std::string& where, const std::string& what)
    : std::runtime_error(file + ": " + (where.empty() ? "" : where + ": ") + what), file_(file), where_(where), detail_(what) {}

InputError::InputError(const std::string& message) : std::runtime_error(message), detail_(message) {}

}  // namespace knuckle
