#include "cald/core/errors.h"

#include "cald/core/check.h"

namespace cald {

InvalidMeshError::InvalidMeshError(const std::string& message,
                                   std::shared_ptr<const MeshReport> report)
    : std::invalid_argument(message), report_(std::move(report)) {}

}  // namespace cald
