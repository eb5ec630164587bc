#pragma once

namespace efish {
/// The library version, "MAJOR.MINOR.PATCH".
const char* Version();
}  // namespace efish
