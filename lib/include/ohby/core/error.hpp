// Typed errors carrying a sysexits-style status; thrown by the library, mapped to exit codes by lib/cli.
#pragma once

#include <stdexcept>
#include <string>

namespace ohby::core {

/// Process exit statuses (sysexits.h), see STYLE.md section 3.
enum class Status : int {
    ok = 0,            ///< success
    failed = 1,        ///< finished, but records were skipped or a check failed
    usage = 64,        ///< command used incorrectly
    data = 65,         ///< input data incorrect
    no_input = 66,     ///< input file missing or unreadable
    unavailable = 69,  ///< device or vehicle unavailable
    internal = 70,     ///< internal software error
    cant_create = 73,  ///< cannot create an output file
    io = 74,           ///< input/output error
    temp_fail = 75,    ///< timed out; may succeed on retry
    protocol = 76,     ///< remote peer refused or broke the protocol
    config = 78,       ///< bad configuration
};

/// Base of every library error. `where` names the place (file:line: field "x"), `what` the problem.
class Error : public std::runtime_error {
public:
    Error(Status status, std::string where, const std::string& what)
        : std::runtime_error(where.empty() ? what : where + ": " + what),
          status_(status), where_(std::move(where)) {}
    Status status() const noexcept { return status_; }
    const std::string& where() const noexcept { return where_; }
    /// The problem without the place: what() less its "where: " prefix.
    std::string message() const { return std::string(what()).substr(where_.empty() ? 0 : where_.size() + 2); }

private:
    Status status_;
    std::string where_;
};

#define OHBY_DEFINE_ERROR(Name, code)                                         \
    class Name : public Error {                                               \
    public:                                                                   \
        explicit Name(const std::string& what) : Error(code, {}, what) {}     \
        Name(std::string where, const std::string& what)                      \
            : Error(code, std::move(where), what) {}                          \
    }

OHBY_DEFINE_ERROR(UsageError, Status::usage);          ///< bad option value or combination
OHBY_DEFINE_ERROR(DataError, Status::data);            ///< malformed or inconsistent input data
OHBY_DEFINE_ERROR(NoInputError, Status::no_input);     ///< input cannot be opened
OHBY_DEFINE_ERROR(UnavailableError, Status::unavailable);  ///< device or peer not there
OHBY_DEFINE_ERROR(InternalError, Status::internal);    ///< a bug: an invariant did not hold
OHBY_DEFINE_ERROR(CantCreateError, Status::cant_create);   ///< output cannot be created
OHBY_DEFINE_ERROR(IoError, Status::io);                ///< read or write failed
OHBY_DEFINE_ERROR(TimeoutError, Status::temp_fail);    ///< timed out
OHBY_DEFINE_ERROR(ProtocolError, Status::protocol);    ///< peer refused or broke the protocol
OHBY_DEFINE_ERROR(ConfigError, Status::config);        ///< bad configuration file or value

#undef OHBY_DEFINE_ERROR

}  // namespace ohby::core
