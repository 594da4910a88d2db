#pragma once
// The four exception types of cald. Every message starts with the name of the function that threw
// and names the count and the first offending element, so that a user can act on it.

#include <memory>
#include <stdexcept>
#include <string>

namespace cald {

struct MeshReport;

/// The mesh cannot be processed (not closed, not genus zero, non-manifold, ...). When the failure
/// comes from check_mesh, report() holds the full report so that a caller can show every problem.
class InvalidMeshError : public std::invalid_argument {
  public:
    explicit InvalidMeshError(const std::string& message,
                              std::shared_ptr<const MeshReport> report = nullptr);
    /// The check report that led to the error, or nullptr.
    [[nodiscard]] const MeshReport* report() const noexcept { return report_.get(); }

  private:
    std::shared_ptr<const MeshReport> report_;
};

/// A parameter is out of its documented range.
class InvalidArgumentError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

/// A file cannot be read or written, or its content is not what its format says.
class IoError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// A numerical step failed (a factorization that is not positive definite, a non-finite result).
class NumericalError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

}  // namespace cald
